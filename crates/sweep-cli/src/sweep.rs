//! Parallel, resumable sweeps over any scenario keys (`aeroctl sweep`).
//!
//! A grid is a list of axes `key = v1, v2, …` (or `a..b` for integers); its cases are the
//! Cartesian product, each a list of `--set` overrides on the base scenario. Every case is
//! validated before any runs. Cases run in parallel with rayon (`jobs` threads), each sequential
//! inside, and each case's row depends only on its own inputs, so the rows are the same whatever
//! the thread count. Rows are written as JSON lines in case order: a finished case is held until
//! every case before it has been written, so the file is byte-identical for any `jobs`.
//!
//! Resuming: the first line of the file records the sweep (base case, overrides, grid, stage);
//! re-running the same command skips the cases already in the file, and a file from a different
//! sweep is refused. A line cut short by a kill is dropped on resume (the file is truncated to
//! its last complete line), so no row is lost, duplicated or truncated.

use crate::{design, identification, outcome, Scenario, ScenarioError};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashSet};
use std::io::{BufRead, Seek, Write};
use std::path::Path;
use std::sync::Mutex;

/// What each case computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Stage {
    /// Open-loop simulation only.
    Simulate,
    /// Experiment + ARX order sweep + selection.
    Identify,
    /// Identification + synthesis + open- and closed-loop simulation (the paper's pipeline).
    Pipeline,
}

/// Errors of a sweep.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    #[error("--grid {0}: expected key=v1,v2,... or key=a..b")]
    Axis(String),
    #[error("case {index} ({overrides}): {source}")]
    Case {
        index: usize,
        overrides: String,
        source: ScenarioError,
    },
    #[error(
        "the grid expands to {cases} cases, more than --max-cases = {max}: pass --yes to run it"
    )]
    TooMany { cases: usize, max: usize },
    #[error("{path} holds a different sweep ({found}); use another --out file or delete it")]
    DifferentSweep { path: String, found: String },
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("--jobs = 0 is not allowed: expected an integer >= 1")]
    Jobs,
}

/// The sweep's identity, the first line of its results file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepHeader {
    pub case: String,
    pub overrides: Vec<String>,
    pub grid: Vec<String>,
    pub stage: Stage,
    pub cases: usize,
}

/// One finished case.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Row {
    pub index: usize,
    pub overrides: Vec<String>,
    pub selected_order: Option<usize>,
    pub gamma: Option<f64>,
    pub open_loop_amplitude: Option<f64>,
    pub closed_loop_amplitude: Option<f64>,
    pub attenuation: Option<f64>,
    pub closed_loop_stable: Option<bool>,
    pub error: Option<String>,
}

/// Parse one `--grid` axis into `key=value` overrides.
pub fn parse_axis(spec: &str) -> Result<Vec<String>, SweepError> {
    let bad = || SweepError::Axis(spec.to_string());
    let (key, values) = spec.split_once('=').ok_or_else(bad)?;
    let key = key.trim();
    if key.is_empty() {
        return Err(bad());
    }
    let values: Vec<String> = match values.split_once("..") {
        Some((a, b)) if !values.contains(',') => {
            let a: i64 = a.trim().parse().map_err(|_| bad())?;
            let b: i64 = b
                .trim()
                .trim_start_matches('=')
                .parse()
                .map_err(|_| bad())?;
            if a > b {
                return Err(bad());
            }
            (a..=b).map(|v| v.to_string()).collect()
        }
        _ => values.split(',').map(|v| v.trim().to_string()).collect(),
    };
    if values.iter().any(String::is_empty) {
        return Err(bad());
    }
    Ok(values.into_iter().map(|v| format!("{key}={v}")).collect())
}

/// The Cartesian product of the axes, first axis slowest.
pub fn expand(axes: &[Vec<String>]) -> Vec<Vec<String>> {
    axes.iter().fold(vec![vec![]], |acc, axis| {
        acc.iter()
            .flat_map(|prefix| {
                axis.iter().map(move |v| {
                    let mut c = prefix.clone();
                    c.push(v.clone());
                    c
                })
            })
            .collect()
    })
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> SweepError {
    SweepError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Run one case (never fails: an error becomes the row's `error`).
pub fn run_case(index: usize, scenario: &Scenario, overrides: Vec<String>, stage: Stage) -> Row {
    let mut row = Row {
        index,
        overrides,
        selected_order: None,
        gamma: None,
        open_loop_amplitude: None,
        closed_loop_amplitude: None,
        attenuation: None,
        closed_loop_stable: None,
        error: None,
    };
    if stage == Stage::Simulate {
        let ol = outcome::run("open loop", scenario, None);
        row.open_loop_amplitude = ol.amplitude;
        row.error = ol.error;
        return row;
    }
    let id = match identification::identify(scenario) {
        Ok(id) => id,
        Err(e) => {
            row.error = Some(e.to_string());
            return row;
        }
    };
    row.selected_order = Some(id.selection.order);
    if stage == Stage::Identify {
        return row;
    }
    let d = match design::design(scenario, &id) {
        Ok(d) => d,
        Err(e) => {
            row.error = Some(e.to_string());
            return row;
        }
    };
    row.gamma = Some(d.gamma);
    let ol = outcome::run("open loop", scenario, None);
    let cl = outcome::run("closed loop", scenario, Some(&d.controller));
    row.open_loop_amplitude = ol.amplitude;
    row.closed_loop_amplitude = cl.amplitude;
    row.closed_loop_stable = Some(cl.stable);
    row.attenuation = match (ol.amplitude, cl.amplitude) {
        (Some(a), Some(b)) if cl.stable && b > 0.0 => Some(a / b),
        _ => None,
    };
    row.error = ol.error.or(cl.error);
    row
}

/// Read an existing results file: check its header, return the finished case indices and the
/// byte length of its complete lines (a cut-off last line is not counted).
fn resume_state(path: &Path, header: &SweepHeader) -> Result<(HashSet<usize>, u64), SweepError> {
    let file = match std::fs::File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((HashSet::new(), 0)),
        Err(e) => return Err(io_err(path, e)),
    };
    let mut reader = std::io::BufReader::new(file);
    let mut done = HashSet::new();
    let mut complete = 0u64;
    let mut line = String::new();
    let mut first = true;
    loop {
        line.clear();
        let n = reader.read_line(&mut line).map_err(|e| io_err(path, e))?;
        if n == 0 || !line.ends_with('\n') {
            break;
        }
        if first {
            let found: SweepHeader =
                serde_json::from_str(line.trim_end()).map_err(|_| SweepError::DifferentSweep {
                    path: path.display().to_string(),
                    found: "not an aeroctl sweep file".into(),
                })?;
            if &found != header {
                return Err(SweepError::DifferentSweep {
                    path: path.display().to_string(),
                    found: format!(
                        "case {}, grid {:?}, overrides {:?}, stage {:?}",
                        found.case, found.grid, found.overrides, found.stage
                    ),
                });
            }
            first = false;
        } else {
            match serde_json::from_str::<Row>(line.trim_end()) {
                Ok(r) => {
                    done.insert(r.index);
                }
                Err(_) => break,
            }
        }
        complete += n as u64;
    }
    Ok((done, complete))
}

/// Rows are written in case order; finished rows wait here until their turn.
struct OrderedWriter {
    file: std::fs::File,
    pending: BTreeMap<usize, String>,
    /// Cases to write, in order (the ones not already in the file).
    order: Vec<usize>,
    next: usize,
}

impl OrderedWriter {
    fn push(&mut self, index: usize, line: String) -> std::io::Result<()> {
        self.pending.insert(index, line);
        while let Some(&want) = self.order.get(self.next) {
            let Some(line) = self.pending.remove(&want) else {
                break;
            };
            // One write per line, so a kill leaves at most one partial line at the end.
            self.file.write_all(line.as_bytes())?;
            self.file.flush()?;
            self.next += 1;
        }
        Ok(())
    }
}

/// Options of a sweep.
pub struct SweepOptions<'a> {
    pub case: &'a str,
    pub overrides: &'a [String],
    pub grid: &'a [String],
    pub stage: Stage,
    pub jobs: usize,
    pub max_cases: usize,
    pub yes: bool,
    pub progress: bool,
}

/// Run (or resume) a sweep into `out`; returns how many cases ran now and how many were skipped.
pub fn run_sweep(opts: &SweepOptions, out: &Path) -> Result<(usize, usize), SweepError> {
    if opts.jobs == 0 {
        return Err(SweepError::Jobs);
    }
    let axes = opts
        .grid
        .iter()
        .map(|g| parse_axis(g))
        .collect::<Result<Vec<_>, _>>()?;
    let cases = expand(&axes);
    if cases.len() > opts.max_cases && !opts.yes {
        return Err(SweepError::TooMany {
            cases: cases.len(),
            max: opts.max_cases,
        });
    }
    // Validate every case before any work.
    let scenarios = cases
        .iter()
        .enumerate()
        .map(|(index, c)| {
            let all: Vec<String> = opts.overrides.iter().chain(c).cloned().collect();
            Scenario::load(opts.case, &all).map_err(|source| SweepError::Case {
                index,
                overrides: c.join(" "),
                source,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let header = SweepHeader {
        case: opts.case.to_string(),
        overrides: opts.overrides.to_vec(),
        grid: opts.grid.to_vec(),
        stage: opts.stage,
        cases: cases.len(),
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    }
    let (done, complete) = resume_state(out, &header)?;
    let mut file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .read(true)
        .write(true)
        .open(out)
        .map_err(|e| io_err(out, e))?;
    // Drop a line cut short by an interrupted run, then append.
    file.set_len(complete).map_err(|e| io_err(out, e))?;
    file.seek(std::io::SeekFrom::End(0))
        .map_err(|e| io_err(out, e))?;
    if complete == 0 {
        let line = serde_json::to_string(&header).expect("header serializes") + "\n";
        file.write_all(line.as_bytes())
            .map_err(|e| io_err(out, e))?;
    }
    let todo: Vec<usize> = (0..cases.len()).filter(|i| !done.contains(i)).collect();
    let skipped = cases.len() - todo.len();
    let writer = Mutex::new(OrderedWriter {
        file,
        pending: BTreeMap::new(),
        order: todo.clone(),
        next: 0,
    });
    let bar = if opts.progress {
        indicatif::ProgressBar::new(todo.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} cases, {elapsed} elapsed, ETA {eta}",
        )
        .expect("valid template"),
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs)
        .build()
        .map_err(|e| io_err(out, e))?;
    let write_error: Mutex<Option<std::io::Error>> = Mutex::new(None);
    pool.install(|| {
        use rayon::prelude::*;
        todo.par_iter().for_each(|&i| {
            let row = run_case(i, &scenarios[i], cases[i].clone(), opts.stage);
            let line = serde_json::to_string(&row).expect("row serializes") + "\n";
            let mut w = writer.lock().expect("writer lock");
            if let Err(e) = w.push(i, line) {
                write_error.lock().expect("error lock").get_or_insert(e);
            }
            bar.inc(1);
        });
    });
    bar.finish_and_clear();
    if let Some(e) = write_error.into_inner().expect("error lock") {
        return Err(io_err(out, e));
    }
    Ok((todo.len(), skipped))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_expand_in_order() {
        let a = parse_axis("beam.elements=10..12").unwrap();
        assert_eq!(
            a,
            ["beam.elements=10", "beam.elements=11", "beam.elements=12"]
        );
        let b = parse_axis("actuator.location=0.5, 0.7").unwrap();
        let c = expand(&[a, b]);
        assert_eq!(c.len(), 6);
        assert_eq!(c[1], ["beam.elements=10", "actuator.location=0.7"]);
        assert!(parse_axis("nokey").is_err());
        assert!(parse_axis("k=3..1").is_err());
    }
}
