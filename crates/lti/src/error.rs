use thiserror::Error;

/// Every failure of the `lti` crate.
///
/// Messages name the matrix or parameter, its value and what is allowed.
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
    #[error(
        "sample time dt = {0} is not allowed: it must be finite and > 0 for a discrete system"
    )]
    InvalidSampleTime(f64),
    /// The operation is only defined for one time domain.
    #[error("{operation} needs a {required} system, got a {got} one")]
    WrongTimeDomain {
        operation: &'static str,
        required: &'static str,
        got: String,
    },
    /// A scalar parameter is out of its allowed range.
    #[error("parameter {name} = {value} is not allowed: {allowed}")]
    InvalidParameter {
        name: &'static str,
        value: String,
        allowed: String,
    },
    /// A channel or state index is out of range.
    #[error("{what} index {index} is out of range (the system has {len})")]
    IndexOutOfRange {
        what: &'static str,
        index: usize,
        len: usize,
    },
    /// A transfer function whose numerator degree exceeds its denominator degree.
    #[error("transfer function entry ({row}, {col}) is improper: numerator degree {num_degree} > denominator degree {den_degree}; a proper one is needed")]
    ImproperTransferFunction {
        row: usize,
        col: usize,
        num_degree: usize,
        den_degree: usize,
    },
    /// A polynomial that must be nonzero (a denominator) is identically zero.
    #[error("{what} is the zero polynomial")]
    ZeroPolynomial { what: String },
    /// A matrix that must be inverted is (numerically) singular.
    #[error(
        "{what} is singular to working precision (reciprocal condition estimate {rcond:e}): {why}"
    )]
    Singular {
        what: String,
        rcond: f64,
        why: String,
    },
    /// A Riccati equation has no stabilizing solution.
    #[error("{equation}: no stabilizing solution: {reason}")]
    NoStabilizingSolution {
        equation: &'static str,
        reason: String,
    },
    /// A Lyapunov/Stein equation has no unique solution.
    #[error("{equation}: no unique solution, eigenvalues {lambda_i} and {lambda_j} of A violate {condition}")]
    LyapunovSingular {
        equation: &'static str,
        lambda_i: String,
        lambda_j: String,
        condition: &'static str,
    },
    /// The operation needs an asymptotically stable system.
    #[error("{operation} needs a stable system: {measure} = {value} (allowed: {allowed})")]
    Unstable {
        operation: &'static str,
        measure: &'static str,
        value: f64,
        allowed: &'static str,
    },
    /// An iterative algorithm did not converge within its iteration limit.
    #[error("{algorithm} did not converge in {iterations} iterations ({detail})")]
    NoConvergence {
        algorithm: &'static str,
        iterations: usize,
        detail: String,
    },
    /// A dense factorization from faer failed.
    #[error("{what} failed: {detail}")]
    Decomposition { what: &'static str, detail: String },
    /// A state-space file that cannot be read (syntax, ragged rows, names, unknown keys).
    #[error("state-space file: {0}")]
    FileFormat(String),
    /// An operation or option that is not supported for this input.
    #[error("{0}")]
    Unsupported(String),
}
