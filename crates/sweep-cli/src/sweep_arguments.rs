//! Rules between a sweep's `--set` overrides and its `--grid` axes, checked before the sweep
//! starts: every key is set in one place only, so that a case's overrides say what it ran.

/// A `--set` or `--grid` argument that contradicts another.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum SweepArgumentError {
    #[error("--grid {key} is given twice ({first} and {second}): give one axis per key")]
    DuplicateAxis {
        key: String,
        first: String,
        second: String,
    },
    #[error(
        "--set {set} and --grid {axis} both set {key}: the grid would silently override the \
         --set (drop one of them)"
    )]
    SetAndGrid {
        key: String,
        set: String,
        axis: String,
    },
}

/// The key of a `key=value` argument, trimmed (`None` without `=`; the sweep reports those).
fn key_of(arg: &str) -> Option<&str> {
    arg.split_once('=').map(|(k, _)| k.trim())
}

/// Refuse a key given by two `--grid` axes, or by a `--set` and a `--grid` axis.
pub fn check(overrides: &[String], grid: &[String]) -> Result<(), SweepArgumentError> {
    for (i, axis) in grid.iter().enumerate() {
        let Some(key) = key_of(axis) else { continue };
        if let Some(second) = grid[i + 1..].iter().find(|a| key_of(a) == Some(key)) {
            return Err(SweepArgumentError::DuplicateAxis {
                key: key.to_string(),
                first: axis.clone(),
                second: second.clone(),
            });
        }
        if let Some(set) = overrides.iter().find(|o| key_of(o) == Some(key)) {
            return Err(SweepArgumentError::SetAndGrid {
                key: key.to_string(),
                set: set.clone(),
                axis: axis.clone(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn duplicate_axes_and_set_grid_overlap_are_refused() {
        let e = check(&[], &v(&["beam.elements=10,20", " beam.elements =30"])).unwrap_err();
        assert!(e.to_string().contains("beam.elements"), "{e}");
        let e = check(&v(&["actuator.location=0.5"]), &v(&["actuator.location=0.6,0.7"]))
            .unwrap_err();
        assert!(matches!(e, SweepArgumentError::SetAndGrid { .. }), "{e}");
        check(&v(&["beam.elements=12"]), &v(&["actuator.location=0.6,0.7"])).unwrap();
    }
}
