//! `aeroctl flutter`: the linear flutter boundary, and with `--controller` the closed loop
//! over λ beside it.

use crate::cli::FlutterArgs;
use anyhow::{Context, Result};
use sweep_cli::closed_loop_flutter::{closed_loop_flutter, FlutterComparison};
use sweep_cli::structural::FlutterBoundary;
use sweep_cli::{controller, gain_schedule, resources, structural};

pub fn run(args: FlutterArgs) -> Result<()> {
    let FlutterArgs {
        common,
        lambda_max,
        points,
        controller,
    } = args;
    let scenario = common.scenario()?;
    let Some(path) = controller else {
        common.afford(&resources::flutter(&scenario, points))?;
        let result = structural::flutter(&scenario, lambda_max, points)?;
        if !common.emit_json("flutter.json", &result)? {
            print!(
                "{}",
                FlutterBoundary {
                    result: &result,
                    lambda_max
                }
            );
        }
        return Ok(());
    };
    if gain_schedule::is_schedule_file(&path) {
        return scheduled(&common, &scenario, &path, lambda_max, points);
    }
    let (k, _) = controller::read(&path)?;
    let design = scenario.aero.lambda.unwrap_or(0.0);
    let top = lambda_max.max(2.0 * design);
    common.afford(&resources::flutter(&scenario, points))?;
    let open_loop = structural::flutter(&scenario, top, points)?;
    let grid: Vec<f64> = open_loop.trace.iter().map(|p| p.lambda).collect();
    let closed_loop = closed_loop_flutter(&scenario, &k, &grid)
        .with_context(|| format!("--controller {}", path.display()))?;
    let both = FlutterComparison {
        closed_loop,
        open_loop,
    };
    // Through a JSON value: its keys sorted at every level, as this output always was.
    if !common.emit_json("flutter.json", &serde_json::to_value(&both)?)? {
        print!("{both}");
    }
    Ok(())
}

/// `flutter --controller SCHEDULE`: the frozen-λ check of the schedule on the grid of
/// `lambda_max` and `points`, whose step must be at most 5.
fn scheduled(
    common: &crate::cli::Common,
    scenario: &sweep_cli::Scenario,
    path: &std::path::Path,
    lambda_max: f64,
    points: usize,
) -> Result<()> {
    let schedule = gain_schedule::Schedule::read(path)?;
    let step = lambda_max / (points.max(2) - 1) as f64;
    if step > gain_schedule::MAX_CHECK_STEP {
        anyhow::bail!(
            "--points = {points} is not allowed with a schedule: the grid step lambda-max / \
             (points - 1) = {step} must be <= {} (expected --points >= {})",
            gain_schedule::MAX_CHECK_STEP,
            (lambda_max / gain_schedule::MAX_CHECK_STEP).ceil() as usize + 1
        );
    }
    common.afford(&resources::flutter(scenario, points))?;
    let grid = gain_schedule::check_grid(lambda_max, step)?;
    let points = gain_schedule::check_schedule(scenario, &schedule, &grid)
        .with_context(|| format!("--controller {}", path.display()))?;
    let check = gain_schedule::ScheduleCheck::new(&schedule, points);
    let csv = gain_schedule::checks_csv(&check.points);
    if !common.emit(&[("schedule_check.csv", &csv)], &check)? {
        print!("{check}");
    }
    Ok(())
}
