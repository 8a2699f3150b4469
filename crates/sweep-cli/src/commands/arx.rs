//! `aeroctl arx`: the ARX order sweep on user data.

use super::print_json;
use crate::cli::ArxArgs;
use anyhow::{Context, Result};
use sweep_cli::identification::OrderSweep;
use sweep_cli::resources::{self, Limits};

pub fn run(args: ArxArgs) -> Result<()> {
    let ArxArgs {
        data,
        orders,
        dt,
        validation_fraction,
        select,
        json,
        yes,
    } = args;
    let (min_order, max_order) = parse_orders(&orders)?;
    if !(dt.is_finite() && dt > 0.0) {
        anyhow::bail!("--dt = {dt} is not allowed: expected a finite number > 0 (s)");
    }
    if !(validation_fraction.is_finite() && (0.0..1.0).contains(&validation_fraction)) {
        anyhow::bail!(
            "--validation-fraction = {validation_fraction} is not allowed: expected a \
             number in [0, 1) (the held-out share at the end of the record)"
        );
    }
    let rule: sysid::OrderSelection =
        serde_json::from_value(serde_json::Value::String(select.clone())).map_err(|_| {
            anyhow::anyhow!(
                "--select = {select} is not allowed: expected paper, min-one-step, min-validation or aic"
            )
        })?;
    if rule == sysid::OrderSelection::MinValidation && validation_fraction == 0.0 {
        anyhow::bail!(
            "--select = min-validation needs a validation record: set --validation-fraction \
             to a number in (0, 1) (the held-out share at the end of the record)"
        );
    }
    let all = sysid::IoData::read_csv_file(&data, dt)
        .with_context(|| format!("--data {}", data.display()))?;
    let (est, val) = if validation_fraction > 0.0 {
        // Rows held out: those from floor((1 − f) n) on (a tiny f rounds 1 − f to 1: none).
        let n = all.len();
        let held = n - ((1.0 - validation_fraction) * n as f64).floor() as usize;
        if held == 0 || held == n {
            anyhow::bail!(
                "--validation-fraction = {validation_fraction} holds out {held} of the {n} rows \
                 of --data: expected a fraction that leaves at least one row on each side"
            );
        }
        let (a, b) = all
            .split(1.0 - validation_fraction)
            .with_context(|| format!("--validation-fraction = {validation_fraction}"))?;
        (a, Some(b))
    } else {
        (all, None)
    };
    resources::arx_sweep(
        ("--orders", &orders),
        "--data rows",
        est.len(),
        val.as_ref().map_or(0, |v| v.len()),
        (min_order, max_order),
    )
    .check(&Limits::command_line(yes))?;
    let options = sysid::SweepOptions {
        min_order,
        max_order,
        ..Default::default()
    };
    let result = sysid::sweep(&est, val.as_ref(), &options).with_context(|| {
        format!("--orders {orders}, --validation-fraction = {validation_fraction}")
    })?;
    let selection =
        sysid::select_order(&result, rule).with_context(|| format!("--select = {select}"))?;
    let report = OrderSweep {
        selection: &selection,
        sweep: &result,
    };
    if json {
        // Through a JSON value: its keys sorted at every level, as this output always was.
        return print_json(&serde_json::to_value(report)?);
    }
    print!("{report}");
    Ok(())
}

/// Parse `N`, `A..B` or `A..=B` (both inclusive, as the paper's order axis).
fn parse_orders(spec: &str) -> Result<(usize, usize)> {
    let bad = || {
        anyhow::anyhow!(
            "--orders = {spec} is not allowed: expected N, A..B or A..=B with 1 <= A <= B"
        )
    };
    let parse = |s: &str| s.trim().parse::<usize>().map_err(|_| bad());
    let (a, b) = match spec.split_once("..") {
        Some((a, b)) => (parse(a)?, parse(b.trim_start_matches('='))?),
        None => {
            let n = parse(spec)?;
            (n, n)
        }
    };
    if a == 0 || a > b {
        return Err(bad());
    }
    Ok((a, b))
}
