//! `aeroctl reproduce`: both paper cases end to end, every claim beside the measured value.

use super::print_json;
use crate::cli::ReproduceArgs;
use anyhow::Result;
use std::fmt;
use std::path::Path;
use sweep_cli::resources::Limits;
use sweep_cli::{reproduce, Scenario};

pub fn run(args: ReproduceArgs) -> Result<()> {
    let ReproduceArgs {
        case,
        overrides,
        json,
        out,
        yes,
    } = args;
    let case: reproduce::Case = case.parse().map_err(anyhow::Error::msg)?;
    let load = |name: &str, runs: bool| -> Result<Option<Scenario>> {
        Ok(if runs {
            Some(Scenario::load(name, &overrides)?)
        } else {
            None
        })
    };
    use reproduce::Case;
    let harmonic = load("harmonic", matches!(case, Case::Harmonic | Case::All))?;
    let flutter = load("flutter", matches!(case, Case::Flutter | Case::All))?;
    let mut estimate = reproduce::estimate(harmonic.as_ref(), flutter.as_ref())?;
    if case == Case::Envelope {
        estimate.add(&reproduce::envelope::work(&overrides)?, 1.0);
    }
    estimate.check(&Limits::command_line(yes))?;
    let r = reproduce::reproduce(case, &overrides)?;
    reproduce::write(&r, &out)?;
    if json {
        return print_json(&r);
    }
    print!(
        "{}",
        Summary {
            reproduction: &r,
            out: &out
        }
    );
    Ok(())
}

/// The claims table of `aeroctl reproduce`, where the report is, and the total time.
struct Summary<'a> {
    reproduction: &'a reproduce::Reproduction,
    out: &'a Path,
}

impl fmt::Display for Summary<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:<32} {:<16} {:<28} verdict",
            "claim", "paper", "measured"
        )?;
        for c in &self.reproduction.claims {
            writeln!(
                f,
                "{:<32} {:<16} {:<28} {}",
                c.id,
                c.paper_value,
                c.measured_value,
                c.verdict.label()
            )?;
        }
        writeln!(f, "report: {}", self.out.join("report.md").display())?;
        writeln!(f, "total {:.1} s", self.reproduction.seconds)
    }
}
