//! `aeroctl limits`: the performance limits of the exact ZOH linearized FEM over a grid of
//! actuator and sensor locations (unstable poles, non-minimum-phase zeros, lower bounds on
//! ‖S‖∞ and ‖T‖∞), with the best placements; `limits.csv`, `limits.svg` and `limits.json`
//! to --out. With `--lambdas`, the same at each λ: `limits.csv` with a `lambda` column and
//! `limits.json` (no chart: one per λ would say less than the CSV).

use crate::cli::LimitsArgs;
use anyhow::{anyhow, Result};
use sweep_cli::placement::{placement_envelope, placement_map};

pub fn run(args: LimitsArgs) -> Result<()> {
    let LimitsArgs {
        common,
        actuators,
        sensors,
        lambdas,
    } = args;
    let scenario = common.scenario()?;
    if let Some(lambdas) = lambdas {
        let env = placement_envelope(&scenario, &actuators, &sensors, &lambdas)?;
        let json = serde_json::to_string_pretty(&env)?;
        let csv = env.to_csv();
        let files = [("limits.csv", csv.as_str()), ("limits.json", json.as_str())];
        if !common.emit(&files, &env)? {
            print!("{env}");
        }
        return Ok(());
    }
    let map = placement_map(&scenario, &actuators, &sensors)?;
    let svg = map
        .chart()
        .to_svg()
        .map_err(|e| anyhow!("rendering limits.svg: {e}"))?;
    let json = serde_json::to_string_pretty(&map)?;
    let csv = map.to_csv();
    let files = [
        ("limits.csv", csv.as_str()),
        ("limits.svg", svg.as_str()),
        ("limits.json", json.as_str()),
    ];
    if !common.emit(&files, &map)? {
        print!("{map}");
    }
    Ok(())
}
