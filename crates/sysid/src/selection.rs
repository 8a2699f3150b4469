//! Order selection rules over a [`SweepResult`].
//!
//! - [`OrderSelection::Paper`]: minimum one-step RMSE `J` among stable models (§IV.A.1: "for
//!   n > 6 the identified model is unstable and thus J = ∞"; n = 5 minimizes J).
//! - [`OrderSelection::MinOneStep`]: minimum `J` regardless of stability (the wording of §IV.B.1,
//!   the flutter case, which mentions no stability requirement).
//! - [`OrderSelection::MinValidation`]: minimum free-run RMSE on the validation record among
//!   stable models (the honest criterion: `J` is evaluated on the estimation data and always
//!   falls with `n`).
//! - [`OrderSelection::Aic`]: minimum Akaike criterion `N ln(SSR/N) + 2p` among stable models.
//!
//! Ties go to the lower order.

use crate::sweep::{OrderFit, SweepResult};
use crate::SysidError;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Which rule picks the order (serde: `"paper"`, `"min-one-step"`, `"min-validation"`, `"aic"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum OrderSelection {
    /// Minimum `J` among stable models (the paper's rule; default).
    #[default]
    Paper,
    /// Minimum `J` over all models.
    MinOneStep,
    /// Minimum free-run validation RMSE among stable models.
    MinValidation,
    /// Minimum AIC among stable models.
    Aic,
}

impl fmt::Display for OrderSelection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            OrderSelection::Paper => "paper",
            OrderSelection::MinOneStep => "min-one-step",
            OrderSelection::MinValidation => "min-validation",
            OrderSelection::Aic => "aic",
        })
    }
}

/// The chosen order and a sentence saying why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Selection {
    pub rule: OrderSelection,
    pub order: usize,
    pub reason: String,
}

fn list(orders: &[usize]) -> String {
    orders
        .iter()
        .map(|n| n.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Apply `rule` to a sweep.
pub fn select_order(result: &SweepResult, rule: OrderSelection) -> Result<Selection, SysidError> {
    let unstable: Vec<usize> = result
        .fits
        .iter()
        .filter(|f| !f.stable)
        .map(|f| f.order)
        .collect();
    let needs_stable = rule != OrderSelection::MinOneStep;
    let candidates: Vec<&OrderFit> = result
        .fits
        .iter()
        .filter(|f| f.stable || !needs_stable)
        .collect();
    let no_order = |reason: String| SysidError::NoEligibleOrder {
        rule: rule.to_string(),
        reason,
    };
    if candidates.is_empty() {
        return Err(no_order(format!(
            "all identified orders ({}) are unstable",
            list(&unstable)
        )));
    }
    // (score, label): lower is better; `None` is ineligible.
    let score = |f: &OrderFit| -> Option<f64> {
        match rule {
            OrderSelection::Paper | OrderSelection::MinOneStep => Some(f.one_step_rmse),
            OrderSelection::MinValidation => f.validation.as_ref().and_then(|v| v.rmse),
            // An exact fit (SSR = 0) has AIC = −∞.
            OrderSelection::Aic => Some(f.aic.unwrap_or(f64::NEG_INFINITY)),
        }
    };
    let mut best: Option<(&OrderFit, f64)> = None;
    for f in &candidates {
        if let Some(v) = score(f) {
            if best.is_none_or(|(_, b)| v < b) {
                best = Some((f, v));
            }
        }
    }
    let Some((chosen, value)) = best else {
        return Err(no_order(if result.validation_samples.is_none() {
            "no validation record was given".into()
        } else {
            "the free run of every stable model diverged".into()
        }));
    };
    let what = match rule {
        OrderSelection::Paper | OrderSelection::MinOneStep => {
            format!("one-step RMSE J = {value:.4e}")
        }
        OrderSelection::MinValidation => format!("free-run validation RMSE = {value:.4e}"),
        OrderSelection::Aic => format!("AIC = {value:.6e}"),
    };
    let among = if needs_stable {
        let mut s = format!("among the {} stable models", candidates.len());
        if !unstable.is_empty() {
            s += &format!(" (unstable: n = {})", list(&unstable));
        }
        s
    } else {
        format!("among all {} models, stable or not", candidates.len())
    };
    let mut reason = format!("n = {}: minimum {what} {among}", chosen.order);
    if !result.rank_deficient.is_empty() {
        let skipped: Vec<usize> = result.rank_deficient.iter().map(|r| r.order).collect();
        reason += &format!("; rank-deficient orders skipped: n = {}", list(&skipped));
    }
    Ok(Selection {
        rule,
        order: chosen.order,
        reason,
    })
}
