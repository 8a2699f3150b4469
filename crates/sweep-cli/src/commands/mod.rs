//! One file per subcommand, each with one `run`: read the arguments, compute through the
//! library, then emit the outputs (`--out` files, `--json`) or print the report's table
//! (each report type prints itself through `Display`).

pub mod arx;
pub mod design;
pub mod flutter;
pub mod h2syn;
pub mod hinfstruct;
pub mod hinfsyn;
pub mod identify;
pub mod limits;
pub mod modes;
pub mod reproduce;
pub mod schedule;
pub mod show_scenario;
pub mod simulate;
pub mod sweep;

use crate::cli::{Common, DesignOutput, Partition};
use anyhow::{Context, Result};
use std::path::Path;
use sweep_cli::identification;
use sweep_cli::output::OutputSet;
use sweep_cli::resources::{self, Limits};
use sweep_cli::Scenario;

impl Common {
    pub fn scenario(&self) -> Result<Scenario> {
        Ok(Scenario::load(&self.case, &self.overrides)?)
    }

    /// Check `estimate` against the machine's memory and the work budget (unless --yes).
    pub fn afford(&self, estimate: &resources::Estimate) -> Result<()> {
        Ok(estimate.check(&Limits::command_line(self.yes))?)
    }

    /// [`emit`] under --out and --json.
    pub fn emit<T: serde::Serialize>(&self, files: &[(&str, &str)], report: &T) -> Result<bool> {
        emit(self.out.as_deref(), self.json, files, report)
    }

    /// [`Self::emit`] for a command whose one output file is its JSON report, `name`.
    pub fn emit_json<T: serde::Serialize>(&self, name: &str, report: &T) -> Result<bool> {
        self.emit(&[(name, &serde_json::to_string_pretty(report)?)], report)
    }
}

pub fn print_json<T: serde::Serialize>(value: &T) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(value)?);
    Ok(())
}

/// A scenario enum's name as written in the TOML (`"paper"` → `paper`).
pub fn name_of<T: serde::Serialize>(v: &T) -> String {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        other => other.map(|v| v.to_string()).unwrap_or_default(),
    }
}

/// The identification stage, its errors under the keys that steer it (a failed order
/// selection names `identification.selection` and the orders swept).
pub fn identify(scenario: &Scenario) -> Result<identification::IdentificationReport> {
    let id = &scenario.identification;
    identification::identify(scenario).with_context(|| {
        format!(
            "identification (identification.selection = {}, identification.max_order = {})",
            name_of(&id.selection),
            id.max_order
        )
    })
}

/// A command's outputs: `files` written into `out` (when given), then `report` printed as
/// JSON on stdout when `json`. Returns `json`: the caller prints its table only without it.
pub fn emit<T: serde::Serialize>(
    out: Option<&Path>,
    json: bool,
    files: &[(&str, &str)],
    report: &T,
) -> Result<bool> {
    if let Some(dir) = out {
        write_files(dir, files)?;
    }
    if json {
        print_json(report)?;
    }
    Ok(json)
}

/// An option error of `hinf` under the command line's name (`rel_tol` is `--rel-tol`).
pub fn option_error(e: hinf::HinfError) -> anyhow::Error {
    match e {
        hinf::HinfError::InvalidOption {
            name,
            value,
            allowed,
        } => anyhow::anyhow!(
            "--{} = {value} is not allowed: expected {allowed}",
            name.trim_start_matches("--").replace('_', "-")
        ),
        other => other.into(),
    }
}

/// The generalized plant of a `--plant` file, errors naming the file, with `--nmeas` and
/// `--ncon` checked against it ([`check_partition`]).
pub fn read_plant(path: &Path, partition: &Partition) -> Result<lti::StateSpace> {
    let context = || format!("--plant {}", path.display());
    let text = std::fs::read_to_string(path).with_context(context)?;
    let plant = sweep_cli::plant_design::read_plant(&text).with_context(context)?;
    check_partition(path, &plant, partition)?;
    Ok(plant)
}

/// `--ncon` controls among the plant's inputs and `--nmeas` measurements among its outputs,
/// each leaving at least one exogenous input `w` and one performance output `z`.
pub fn check_partition(path: &Path, plant: &lti::StateSpace, partition: &Partition) -> Result<()> {
    for (option, value, have, what) in [
        ("--ncon", partition.ncon, plant.ninputs(), "inputs"),
        ("--nmeas", partition.nmeas, plant.noutputs(), "outputs"),
    ] {
        if value == 0 || value >= have {
            anyhow::bail!(
                "{option} = {value} is not allowed: --plant {} has {have} {what}, so expected \
                 1 <= {option} < {have} (the rest are the exogenous channels)",
                path.display()
            );
        }
    }
    Ok(())
}

/// A design on plant files: its controller.json under --out, its report under --json, else
/// its summary line.
pub fn emit_plant_design(
    output: &DesignOutput,
    d: &sweep_cli::plant_design::PlantDesign,
) -> Result<()> {
    if !emit(
        output.out.as_deref(),
        output.json,
        &[("controller.json", &d.file.to_json_pretty()?)],
        &d.report,
    )? {
        println!("{}", d.summary);
    }
    Ok(())
}

/// Write `files` (name, contents) into `dir` as one set: all of them or none.
fn write_files(dir: &Path, files: &[(&str, &str)]) -> Result<()> {
    let mut set = OutputSet::new(dir)?;
    for (name, contents) in files {
        set.add(name, contents.as_bytes())?;
    }
    set.commit()?;
    Ok(())
}
