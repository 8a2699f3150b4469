//! `aeroctl schedule`: a gain schedule over λ built and checked at frozen λ on the full
//! linearized FEM; `schedule.json` and `schedule_check.csv` to --out.

use crate::cli::ScheduleArgs;
use anyhow::Result;
use sweep_cli::gain_schedule::{build_schedule, checks_csv, ScheduleCheck};

pub fn run(args: ScheduleArgs) -> Result<()> {
    let ScheduleArgs {
        common,
        lambda_max,
        step,
    } = args;
    let scenario = common.scenario()?;
    let (schedule, points) = build_schedule(&scenario, lambda_max, step)?;
    let file = serde_json::to_string_pretty(&schedule.file)?;
    let csv = checks_csv(&points);
    let check = ScheduleCheck::new(&schedule, points);
    let files = [
        ("schedule.json", file.as_str()),
        ("schedule_check.csv", csv.as_str()),
    ];
    if !common.emit(&files, &check)? {
        print!("{check}");
    }
    Ok(())
}
