use thiserror::Error;

/// Every failure of the `lti` crate.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum LtiError {
    /// A matrix has the wrong shape for its role.
    #[error("dimension mismatch: {what} is {rows}x{cols}, expected {expected}")]
    Dimension {
        what: String,
        rows: usize,
        cols: usize,
        expected: String,
    },
    /// A matrix contains NaN or infinity.
    #[error("matrix {what} has a non-finite entry {value} at ({row}, {col})")]
    NonFinite {
        what: String,
        row: usize,
        col: usize,
        value: f64,
    },
    /// Two systems with different sample times were combined.
    #[error("sample time mismatch: {left} vs {right}")]
    SampleTimeMismatch { left: String, right: String },
    /// Invalid sample time.
    #[error("sample time dt = {0} is not allowed: it must be finite and > 0 for a discrete system")]
    InvalidSampleTime(f64),
}
