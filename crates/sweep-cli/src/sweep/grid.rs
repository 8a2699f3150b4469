//! The product grid of a sweep: axes, the number of cases, and case `i` computed from `i`.
//!
//! An axis is `key = v1, v2, …` or an inclusive integer range `key = a..b`. The grid's cases are
//! the Cartesian product of the axes, first axis slowest: with axis sizes `n_1, …, n_m`, case
//!
//! ```text
//! i = Σ_j d_j · Π_{l>j} n_l,   0 ≤ d_j < n_j
//! ```
//!
//! takes value `d_j` of axis `j` (mixed-radix digits of `i`). The size `N = Π n_j` is computed
//! with checked arithmetic before anything is expanded, and no case list is ever built: a range
//! axis is two integers, and a case's overrides are decoded from its index on demand. So
//! `--grid identification.seed=1..1000000000000` costs nothing until it is run.

use super::SweepError;

/// The values of one axis.
#[derive(Debug, Clone, PartialEq)]
enum Values {
    /// Listed values, as typed.
    List(Vec<String>),
    /// The integers `start..=end`.
    Range { start: i64, end: i64 },
}

/// One `--grid` axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    key: String,
    values: Values,
}

impl Axis {
    /// Parse `key=v1,v2,...` or `key=a..b` (also `a..=b`; integers, `a ≤ b`).
    pub fn parse(spec: &str) -> Result<Self, SweepError> {
        let bad = || SweepError::Axis(spec.to_string());
        let (key, values) = spec.split_once('=').ok_or_else(bad)?;
        let key = key.trim();
        if key.is_empty() {
            return Err(bad());
        }
        let values = match values.split_once("..") {
            Some((a, b)) if !values.contains(',') => {
                let start: i64 = a.trim().parse().map_err(|_| bad())?;
                let end: i64 = b
                    .trim()
                    .trim_start_matches('=')
                    .parse()
                    .map_err(|_| bad())?;
                if start > end {
                    return Err(bad());
                }
                Values::Range { start, end }
            }
            _ => {
                let list: Vec<String> = values.split(',').map(|v| v.trim().to_string()).collect();
                if list.iter().any(String::is_empty) {
                    return Err(bad());
                }
                Values::List(list)
            }
        };
        Ok(Axis {
            key: key.to_string(),
            values,
        })
    }

    /// The scenario key this axis sets.
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The number of values (a full `i64` range has 2⁶⁴ of them, hence `u128`).
    pub fn len(&self) -> u128 {
        match &self.values {
            Values::List(v) => v.len() as u128,
            Values::Range { start, end } => (i128::from(*end) - i128::from(*start) + 1) as u128,
        }
    }

    /// Never true: parsing refuses empty axes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The override `key=value` of value `d` (`d < len()`).
    fn value(&self, d: u128) -> String {
        match &self.values {
            Values::List(v) => format!("{}={}", self.key, v[d as usize]),
            Values::Range { start, .. } => {
                format!("{}={}", self.key, i128::from(*start) + d as i128)
            }
        }
    }
}

/// The Cartesian product of the axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    axes: Vec<Axis>,
    cases: usize,
}

impl Grid {
    /// Parse the `--grid` specs; an axis key given twice is refused, and so is a grid of more
    /// cases than this machine can index (`usize`).
    pub fn parse(specs: &[String]) -> Result<Self, SweepError> {
        let axes = specs
            .iter()
            .map(|s| Axis::parse(s))
            .collect::<Result<Vec<_>, _>>()?;
        for (i, a) in axes.iter().enumerate() {
            if let Some(j) = axes[..i].iter().position(|b| b.key == a.key) {
                return Err(SweepError::DuplicateAxis {
                    key: a.key.clone(),
                    first: specs[j].clone(),
                    second: specs[i].clone(),
                });
            }
        }
        let size = axes
            .iter()
            .try_fold(1u128, |acc, a| acc.checked_mul(a.len()));
        let cases =
            size.and_then(|n| usize::try_from(n).ok())
                .ok_or_else(|| SweepError::Unindexable {
                    axes: axes
                        .iter()
                        .map(|a| format!("{} ({} values)", a.key, a.len()))
                        .collect::<Vec<_>>()
                        .join(" × "),
                })?;
        Ok(Grid { axes, cases })
    }

    /// The axes, in the order given.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// The number of cases `Π n_j` (1 for no axes: the base scenario alone).
    pub fn len(&self) -> usize {
        self.cases
    }

    /// True for a grid with an empty axis (never: parsing refuses them).
    pub fn is_empty(&self) -> bool {
        self.cases == 0
    }

    /// The overrides of case `index` (`index < len()`), one per axis, in axis order.
    #[track_caller]
    pub fn case(&self, index: usize) -> Vec<String> {
        assert!(
            index < self.cases,
            "case {index} of a {}-case grid",
            self.cases
        );
        let mut rest = index as u128;
        let mut digits = vec![0u128; self.axes.len()];
        for (d, a) in digits.iter_mut().zip(&self.axes).rev() {
            *d = rest % a.len();
            rest /= a.len();
        }
        self.axes
            .iter()
            .zip(digits)
            .map(|(a, d)| a.value(d))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(specs: &[&str]) -> Result<Grid, SweepError> {
        Grid::parse(&specs.iter().map(|s| s.to_string()).collect::<Vec<_>>())
    }

    /// Reference: the product written out by hand, first axis slowest.
    #[test]
    fn cases_are_the_product_first_axis_slowest() {
        let g = grid(&["beam.elements=10..12", "actuator.location=0.5, 0.7"]).unwrap();
        assert_eq!(g.len(), 6);
        let all: Vec<Vec<String>> = (0..6).map(|i| g.case(i)).collect();
        let expected = [
            ["beam.elements=10", "actuator.location=0.5"],
            ["beam.elements=10", "actuator.location=0.7"],
            ["beam.elements=11", "actuator.location=0.5"],
            ["beam.elements=11", "actuator.location=0.7"],
            ["beam.elements=12", "actuator.location=0.5"],
            ["beam.elements=12", "actuator.location=0.7"],
        ];
        assert_eq!(all, expected);
        assert_eq!(grid(&[]).unwrap().len(), 1);
        assert!(grid(&[]).unwrap().case(0).is_empty());
    }

    #[test]
    fn bad_axes_are_refused() {
        for bad in ["nokey", "=1,2", "k=3..1", "k=1,,2", "k=a..2", "k="] {
            assert!(
                matches!(grid(&[bad]), Err(SweepError::Axis(_))),
                "{bad} accepted"
            );
        }
        let e = grid(&["k.a=1,2", " k.a =3"]).unwrap_err();
        assert!(matches!(&e, SweepError::DuplicateAxis { key, .. } if key == "k.a"));
        assert_eq!(
            e.to_string(),
            "--grid k.a is given twice (k.a=1,2 and  k.a =3): give one axis per key"
        );
    }

    /// A huge range is two integers: its size and its last case come without expanding it.
    #[test]
    fn huge_grids_are_sized_not_expanded() {
        let g = grid(&["identification.seed=1..1000000000000", "a.b=x,y"]).unwrap();
        assert_eq!(g.len(), 2_000_000_000_000);
        assert_eq!(
            g.case(g.len() - 1),
            ["identification.seed=1000000000000", "a.b=y"]
        );
        // The full i64 range times itself overflows usize: refused, naming the axes.
        let full = format!("k.a={}..{}", i64::MIN, i64::MAX);
        let e = grid(&[&full, "k.b=0..1"]).unwrap_err();
        assert!(
            e.to_string().contains("k.a (18446744073709551616 values)"),
            "{e}"
        );
        let extreme = grid(&[&full.replace("k.a", "k.c")]);
        assert!(extreme.is_err() || usize::BITS > 64);
    }
}
