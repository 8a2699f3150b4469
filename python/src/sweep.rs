//! Sweeps from Python: the plan both executors enumerate, one case, and the sweep file.
//!
//! `SweepPlan` is `sweep_cli::sweep::Sweep` (the grid parsed, sized and checked against
//! `max_cases` in Rust, cases decoded from their index), `SweepPlan.run(i)` is the function the
//! rayon sweep runs per case, and `SweepFile` is the locked, verified, case-ordered writer of
//! `aeroctl sweep`. The Python executors (`aeroctl.dask`) only schedule and move JSON lines.

use crate::convert::{count, json, option};
use crate::errors::{self, detached};
use pyo3::prelude::*;
use sweep_cli::sweep::{self, Stage, Sweep, SweepFile};

fn stage(name: &str) -> PyResult<Stage> {
    option("stage", name, "simulate, identify or pipeline")
}

/// A sweep: base case, common overrides, grid specs and stage; a sequence of its cases'
/// grid overrides (`plan[i]`), with the stable `id` of its header.
#[pyclass(module = "aeroctl._core", name = "SweepPlan", frozen)]
pub struct PySweepPlan {
    inner: Sweep,
}

#[pymethods]
impl PySweepPlan {
    #[new]
    #[pyo3(signature = (case, overrides, grid, stage_name="pipeline", max_cases=1000, yes=false))]
    fn new(
        case: &str,
        overrides: Vec<String>,
        grid: Vec<String>,
        stage_name: &str,
        max_cases: i64,
        yes: bool,
    ) -> PyResult<Self> {
        let max_cases = count("max_cases", max_cases, 1)?;
        let inner = Sweep::new(case, &overrides, &grid, stage(stage_name)?, max_cases, yes)
            .map_err(errors::sweep)?;
        Ok(PySweepPlan { inner })
    }

    /// Load every case's scenario (GIL released); raises on the lowest-index bad case.
    fn validate(&self, py: Python<'_>) -> PyResult<()> {
        detached(py, || self.inner.validate().map_err(errors::sweep))
    }

    /// 16 hex digits naming the sweep (FNV-1a of the header): equal plans, equal ids.
    #[getter]
    fn id(&self) -> String {
        self.inner.id()
    }

    /// The header line of the sweep file, as JSON text.
    #[getter]
    fn header(&self) -> PyResult<String> {
        json(self.inner.header())
    }

    #[getter]
    fn case(&self) -> String {
        self.inner.header().case.clone()
    }

    #[getter]
    fn overrides(&self) -> Vec<String> {
        self.inner.header().overrides.clone()
    }

    #[getter]
    fn grid(&self) -> Vec<String> {
        self.inner.header().grid.clone()
    }

    #[getter]
    fn stage(&self) -> String {
        json(&self.inner.header().stage)
            .map(|s| s.trim_matches('"').to_string())
            .unwrap_or_default()
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    /// The grid overrides of case `index` (negative counts from the end).
    fn __getitem__(&self, index: isize) -> PyResult<Vec<String>> {
        let n = self.inner.len() as isize;
        let i = if index < 0 { index + n } else { index };
        if !(0..n).contains(&i) {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "case {index} of a {n}-case sweep"
            )));
        }
        Ok(self.inner.case_overrides(i as usize))
    }

    /// Run case `index` and return its row as the JSON line the sweep file holds (GIL
    /// released; a failing case is a row with `error`, a bad scenario raises).
    fn run(&self, py: Python<'_>, index: i64) -> PyResult<String> {
        let index = count("index", index, 0)?;
        if index >= self.inner.len() {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "case {index} of a {}-case sweep",
                self.inner.len()
            )));
        }
        detached(py, || json(&self.inner.run(index).map_err(errors::sweep)?))
    }

    /// Open (create, lock, verify, repair) the sweep file at `path`.
    fn open(&self, path: std::path::PathBuf) -> PyResult<PySweepFile> {
        Ok(PySweepFile {
            inner: Some(self.inner.open(&path).map_err(errors::sweep)?),
        })
    }
}

/// The locked sweep file of a plan; rows go in with `push(json_line)` in any order and are
/// written in case order. Holds the lock until `finish()`, `close()` or garbage collection.
#[pyclass(module = "aeroctl._core", name = "SweepFile")]
pub struct PySweepFile {
    inner: Option<SweepFile>,
}

impl PySweepFile {
    fn file(&mut self) -> PyResult<&mut SweepFile> {
        self.inner
            .as_mut()
            .ok_or_else(|| errors::input("the sweep file is closed"))
    }
}

#[pymethods]
impl PySweepFile {
    /// The next case to write: the file holds rows `0..next`.
    #[getter]
    fn next(&mut self) -> PyResult<usize> {
        Ok(self.file()?.next())
    }

    /// Rows already in the file when it was opened (skipped by a rerun).
    #[getter]
    fn done(&mut self) -> PyResult<usize> {
        Ok(self.file()?.resume().done)
    }

    /// The line describing a repair on open (`None` when none was needed).
    #[getter]
    fn repair_note(&mut self) -> PyResult<Option<String>> {
        let f = self.file()?;
        Ok(f.resume().repair_note(f.path()))
    }

    /// Rows waiting for an earlier case.
    #[getter]
    fn pending(&mut self) -> PyResult<usize> {
        Ok(self.file()?.pending())
    }

    /// Accept one row (its JSON line, as `SweepPlan.run` returns it).
    fn push(&mut self, line: &str) -> PyResult<()> {
        self.file()?.push_json(line).map_err(errors::sweep)
    }

    /// Flush, release the lock and return the number of rows in the file; raises if a row is
    /// still waiting for an earlier case.
    fn finish(&mut self) -> PyResult<usize> {
        let f = self
            .inner
            .take()
            .ok_or_else(|| errors::input("the sweep file is closed"))?;
        f.finish().map_err(errors::sweep)
    }

    /// Release the lock without the completeness check (rows written so far stay).
    fn close(&mut self) {
        self.inner = None;
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __exit__(
        &mut self,
        _kind: &Bound<'_, PyAny>,
        _value: &Bound<'_, PyAny>,
        _traceback: &Bound<'_, PyAny>,
    ) {
        self.close();
    }
}

/// One case, as the sweep runs it: the row of `case` + `overrides` + `case_overrides` at
/// `stage`, as JSON text (GIL released). A bad scenario raises `ScenarioError`; a case that
/// fails on valid input is a row with `error`.
#[pyfunction]
#[pyo3(signature = (case, overrides, case_overrides, stage_name="pipeline", index=0))]
pub fn run_case(
    py: Python<'_>,
    case: &str,
    overrides: Vec<String>,
    case_overrides: Vec<String>,
    stage_name: &str,
    index: i64,
) -> PyResult<String> {
    let index = count("index", index, 0)?;
    let stage = stage(stage_name)?;
    let all: Vec<String> = overrides.iter().chain(&case_overrides).cloned().collect();
    let scenario = sweep_cli::Scenario::load(case, &all).map_err(errors::scenario)?;
    detached(py, || {
        json(&sweep::run_case(index, &scenario, case_overrides, stage))
    })
}
