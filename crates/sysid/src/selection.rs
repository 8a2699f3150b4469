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
    let unstable = result.unstable_orders();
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::ArxModel;
    use crate::sweep::{SweepOptions, Validation};

    /// A sweep table made by hand: (order, J, stable, validation RMSE).
    fn table(rows: &[(usize, f64, bool, Option<f64>)]) -> SweepResult {
        let fits = rows
            .iter()
            .map(|&(order, j, stable, val)| OrderFit {
                order,
                parameters: 2 * order,
                rows: 100 - order,
                model: ArxModel {
                    a: vec![0.0; order],
                    b: vec![0.0; order],
                    delay: 0,
                    dt: 1.0,
                },
                one_step_rmse: j,
                ssr: j * j * (100 - order) as f64,
                aic: Some((100 - order) as f64 * (j * j).ln() + 4.0 * order as f64),
                validation: val.map(|rmse| Validation {
                    samples: 50,
                    rmse: Some(rmse),
                    fit_percent: None,
                }),
                max_pole_radius: if stable { 0.9 } else { 1.1 },
                stable,
                poles: Vec::new(),
                diag_ratio: 0.1,
            })
            .collect();
        SweepResult {
            options: SweepOptions {
                max_order: rows.len(),
                ..Default::default()
            },
            dt: 1.0,
            estimation_samples: 100,
            validation_samples: Some(50),
            fits,
            rank_deficient: Vec::new(),
        }
    }

    #[test]
    fn each_rule_picks_its_minimum() {
        // Reference: the rules' definitions applied by hand to this table. J falls with n (as it
        // does on estimation data), orders 4 and 5 are unstable, validation error is lowest at 2.
        let t = table(&[
            (1, 1.0, true, Some(1.2)),
            (2, 0.5, true, Some(0.6)),
            (3, 0.4, true, Some(0.7)),
            (4, 0.3, false, Some(9.0)),
            (5, 0.2, false, None),
        ]);
        let paper = select_order(&t, OrderSelection::Paper).unwrap();
        assert_eq!(paper.order, 3);
        assert!(
            paper
                .reason
                .contains("among the 3 stable models (unstable: n = 4, 5)"),
            "{}",
            paper.reason
        );
        assert_eq!(
            select_order(&t, OrderSelection::MinOneStep).unwrap().order,
            5
        );
        assert_eq!(
            select_order(&t, OrderSelection::MinValidation)
                .unwrap()
                .order,
            2
        );
        // AIC = N ln J² + 2p: order 1: 99·0 + 4 = 4; 2: 98 ln 0.25 + 8 ≈ −127.9; 3: 97 ln 0.16 + 12 ≈ −165.8.
        assert_eq!(select_order(&t, OrderSelection::Aic).unwrap().order, 3);
    }

    #[test]
    fn no_stable_model_is_an_error() {
        let t = table(&[(1, 1.0, false, None), (2, 0.5, false, None)]);
        let e = select_order(&t, OrderSelection::Paper).unwrap_err();
        assert!(
            e.to_string()
                .contains("all identified orders (1, 2) are unstable"),
            "{e}"
        );
        assert_eq!(
            select_order(&t, OrderSelection::MinOneStep).unwrap().order,
            2
        );
    }
}
