//! `aeroctl simulate`: the sampled-data simulation of the nonlinear FEM, open or closed loop.

use crate::cli::SimulateArgs;
use anyhow::Result;
use sweep_cli::{controller, gain_schedule, resources, structural};

pub fn run(args: SimulateArgs) -> Result<()> {
    let SimulateArgs { common, controller } = args;
    let scenario = common.scenario()?;
    if let Some(path) = controller
        .as_deref()
        .filter(|p| gain_schedule::is_schedule_file(p))
    {
        let schedule = gain_schedule::Schedule::read(path)?;
        common.afford(&resources::simulate(&scenario, schedule.max_states()))?;
        let report =
            structural::simulate_with(&scenario, structural::Feedback::Schedule(&schedule))
                .map_err(|e| {
                    anyhow::Error::from(e).context(format!("--controller {}", path.display()))
                })?;
        if !common.emit(&[("simulate.csv", &report.series.to_csv())], &report)? {
            print!("{report}");
        }
        return Ok(());
    }
    let k = match &controller {
        Some(path) => Some(controller::read(path)?.0),
        None => None,
    };
    common.afford(&resources::simulate(
        &scenario,
        k.as_ref().map_or(0, |k| k.nstates()),
    ))?;
    // A controller that does not fit the loop (its size, its dt) is the --controller file's.
    let report =
        structural::simulate(&scenario, k.as_ref()).map_err(|e| match (e, &controller) {
            (e @ structural::SimulationError::Controller(_), Some(path)) => {
                anyhow::Error::from(e).context(format!("--controller {}", path.display()))
            }
            (e, _) => e.into(),
        })?;
    if !common.emit(&[("simulate.csv", &report.series.to_csv())], &report)? {
        print!("{report}");
    }
    Ok(())
}
