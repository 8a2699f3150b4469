//! `aeroctl design`: identify the model (or read a saved identification, or reduce the
//! linearized FEM), then synthesize the controller.

use super::name_of;
use crate::cli::DesignArgs;
use anyhow::{Context, Result};
use std::fmt;
use sweep_cli::controller::ControllerFile;
use sweep_cli::envelope::check_envelope;
use sweep_cli::full_model::check_on_full_model;
use sweep_cli::linearized::LinearizedModel;
use sweep_cli::synthesis::DesignReport;
use sweep_cli::{design, envelope_design, identification, resources};

/// The controller of `--start`, checked against what the scenario's fixed-order search
/// designs (its order and sample time) before any work.
fn start_controller(
    path: &std::path::Path,
    scenario: &sweep_cli::Scenario,
) -> Result<lti::StateSpace> {
    let shown = path.display();
    if scenario.identification.method != sweep_cli::config::DesignModelMethod::Linearized
        || scenario.synthesis.method != sweep_cli::config::SynthesisMethod::FixedOrder
    {
        anyhow::bail!(
            "--start {shown}: a start of the fixed-order search on the linearized FEM: set \
             identification.method = \"linearized\" and synthesis.method = \"fixed-order\""
        );
    }
    let (k, _) = sweep_cli::controller::read(path).with_context(|| format!("--start {shown}"))?;
    let order = scenario.synthesis.controller_order;
    let dt = scenario.sampling.dt;
    if k.nstates() != order || k.ninputs() != 1 || k.noutputs() != 1 {
        anyhow::bail!(
            "--start {shown}: a controller of {} states, {} inputs and {} outputs is not \
             allowed: expected synthesis.controller_order = {order} states, 1 input, 1 output",
            k.nstates(),
            k.ninputs(),
            k.noutputs()
        );
    }
    if k.sample_time != lti::SampleTime::Discrete(dt) {
        anyhow::bail!(
            "--start {shown}: sample time {} s is not allowed: expected sampling.dt = {dt} s",
            k.sample_time.dt()
        );
    }
    Ok(k)
}

pub fn run(args: DesignArgs) -> Result<()> {
    let DesignArgs {
        common,
        identification: saved,
        allow_unstable_full_model,
        start,
    } = args;
    let scenario = common.scenario()?;
    common.afford(&resources::design_command(&scenario, saved.is_some()))?;
    let linearized =
        scenario.identification.method == sweep_cli::config::DesignModelMethod::Linearized;
    if linearized && saved.is_some() {
        anyhow::bail!(
            "--identification cannot be used with identification.method = linearized \
             (the design model is the linearized FEM, not an identification)"
        );
    }
    let syn = &scenario.synthesis;
    let start = match &start {
        Some(path) => vec![start_controller(path, &scenario)?],
        None => Vec::new(),
    };
    let context = || {
        format!(
            "synthesis (synthesis.method = {}, synthesis.interconnection = {})",
            name_of(&syn.method),
            name_of(&syn.interconnection)
        )
    };
    let mut refinement = None;
    let (source, reduction, report) = if linearized {
        // with synthesis.envelope_refinement, the design set grows by the check grid's worst
        // points (sweep_cli::envelope_design)
        let (m, d, r) =
            envelope_design::design_linearized_from(&scenario, &start).with_context(context)?;
        refinement = r;
        (
            "linearized FEM, balanced truncation".to_string(),
            Some(m),
            d,
        )
    } else {
        let id = match &saved {
            Some(path) => identification::read_report(path, &scenario)?,
            None => super::identify(&scenario)?,
        };
        let d = design::design(&scenario, &id).with_context(context)?;
        (format!("ARX, selected by {}", id.selection.rule), None, d)
    };
    // the controller on the full linearized FEM: a design on the reduced model that fails
    // there is not a success (an ARX design is reported, its model is not the FEM's)
    let full_model = check_on_full_model(&scenario, &report.controller)
        .context("checking the controller on the full linearized FEM")?;
    // over an envelope the scenario's own condition need not be a design point: the envelope's
    // check below decides there
    let envelope_design = !syn.robust_over.is_empty();
    if linearized && !envelope_design && !full_model.stable && !allow_unstable_full_model {
        anyhow::bail!(
            "the controller designed on the {}-state reduced model destabilizes the full \
             linearized FEM ({} states){}: closed-loop spectral radius {:.6} > 1; raise \
             synthesis.order, or pass --allow-unstable-full-model to keep it",
            report.model_order,
            full_model.full_order,
            full_model
                .lambda
                .map(|l| format!(" at aero.lambda = {l}"))
                .unwrap_or_default(),
            full_model.closed_loop_radius
        );
    }
    // a controller designed over an envelope: checked on the full model at every point of it
    let envelope = check_envelope(&scenario, &report.controller)
        .context("checking the controller over synthesis.robust_over on the full linearized FEM")?;
    if let Some(e) = envelope.as_ref().filter(|_| !allow_unstable_full_model) {
        e.require_stable()
            .map_err(|e| anyhow::anyhow!("{e}; pass --allow-unstable-full-model to keep it"))?;
    }
    let info = report.controller_info();
    let file = ControllerFile::new(&report.controller, info);
    let record = serde_json::json!({
        "design": report,
        "reduction": reduction,
        "full_model": full_model,
        "envelope": envelope,
        "refinement": refinement,
        "controller": file,
    });
    // design.json records what the terminal prints: the full model's ‖S‖∞, ‖T‖∞, disk margin
    // and their ratios to the bounds, and the envelope's check
    let files = [
        ("controller.json", file.to_json_pretty()?),
        ("design.json", serde_json::to_string_pretty(&record)?),
    ];
    let files: Vec<(&str, &str)> = files.iter().map(|(n, t)| (*n, t.as_str())).collect();
    if common.emit(&files, &record)? {
        return Ok(());
    }
    let summary = DesignSummary {
        report: &report,
        reduction: reduction.as_ref(),
        source: &source,
    };
    print!("{summary}");
    print!("{full_model}");
    if let Some(r) = &refinement {
        print!("{r}");
    }
    if let Some(e) = &envelope {
        print!("{e}");
    }
    Ok(())
}

/// The summary of `aeroctl design`: the design model, its performance limits, the γ bracket
/// and the controller.
struct DesignSummary<'a> {
    report: &'a DesignReport,
    reduction: Option<&'a LinearizedModel>,
    /// Where the design model came from (ARX and its selection rule, or the reduced FEM).
    source: &'a str,
}

impl fmt::Display for DesignSummary<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (report, source) = (self.report, self.source);
        writeln!(
            f,
            "model order {} ({source}), interconnection {:?}, method {:?}",
            report.model_order, report.interconnection, report.method
        )?;
        if let Some(m) = self.reduction {
            writeln!(
                f,
                "reduced from {} states: {} unstable kept exactly, kept Hankel singular values {:?}, \
                 H-inf error bound {:.3e}",
                m.full_order,
                m.unstable_order,
                m.kept_hankel_singular_values
                    .iter()
                    .map(|s| format!("{s:.3e}"))
                    .collect::<Vec<_>>(),
                m.error_bound
            )?;
        }
        write!(f, "{}", LimitsBlock("design model", &report.limits))?;
        if let Some(m) = self.reduction {
            write!(
                f,
                "{}",
                LimitsBlock("linearized FEM (exact ZOH)", &m.full_limits)
            )?;
        }
        writeln!(
            f,
            "achieved ||S||_inf = {:.4}, ||T||_inf = {:.4} on the design model",
            report.sensitivity_peak, report.complementary_peak
        )?;
        writeln!(
            f,
            "gamma_opt in ({:.6}, {:.6}], controller built at gamma = {:.6} (||T_zw||_inf = {:.6})",
            report.gamma_opt_bracket.0,
            report.gamma_opt_bracket.1,
            report.gamma,
            report.closed_loop_norm
        )?;
        writeln!(f, "controller order {}", report.controller_order)?;
        if let Some(fo) = &report.fixed_order {
            writeln!(
                f,
                "fixed-order search: winning start {}, optimality measure {:.2e}, {}",
                fo.winning_start, fo.optimality, fo.status
            )?;
            for m in &fo.models {
                writeln!(
                    f,
                    "  {:<28} ||T_zw||_inf = {:.6}, closed-loop spectral radius {:.6}",
                    if m.setting.is_empty() {
                        "scenario model"
                    } else {
                        &m.setting
                    },
                    m.closed_loop.closed_loop_norm,
                    m.closed_loop.spectral_radius
                )?;
            }
        }
        Ok(())
    }
}

/// The performance limits of a model (what it is, the limits), one block of lines.
struct LimitsBlock<'a>(&'a str, &'a hinf::PerformanceLimits);

impl fmt::Display for LimitsBlock<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let LimitsBlock(what, l) = *self;
        let list = |v: &[(f64, f64)]| {
            if v.is_empty() {
                return "none".to_string();
            }
            v.iter()
                .map(|(re, im)| format!("{re:.5}{im:+.5}i (|z| {:.5})", re.hypot(*im)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(f, "limits of the {what}:")?;
        writeln!(f, "  unstable poles        {}", list(&l.unstable_poles))?;
        writeln!(
            f,
            "  non-min.-phase zeros  {}",
            list(&l.nonminimum_phase_zeros)
        )?;
        writeln!(
            f,
            "  no controller achieves ||S||_inf < {:.4} or ||T||_inf < {:.4}",
            l.sensitivity_bound, l.complementary_bound
        )
    }
}
