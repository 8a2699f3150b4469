use thiserror::Error;

/// Every failure of the `sysid` crate.
///
/// Variants carry what a user needs to find the problem: the row and column of a CSV file,
/// the order and the numerical rank of a regression, the signal and sample of a NaN.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum SysidError {
    /// An ARX order outside the allowed range.
    #[error("ARX order {what} = {value} is not allowed: orders must be >= 1{detail}")]
    InvalidOrder {
        what: &'static str,
        value: usize,
        detail: String,
    },
    /// The input and output records have different lengths.
    #[error("input u has {u_len} samples but output y has {y_len}: they must be equally long")]
    LengthMismatch { u_len: usize, y_len: usize },
    /// A sample is NaN or infinite.
    #[error("signal {signal} has a non-finite value {value} at sample k = {index}; all samples must be finite")]
    NonFinite {
        signal: &'static str,
        index: usize,
        value: f64,
    },
    /// Invalid sample time.
    #[error("sample time dt = {0} s is not allowed: it must be finite and > 0")]
    InvalidSampleTime(f64),
    /// The record is too short for the requested order: fewer equations than unknowns.
    #[error(
        "{samples} samples are too few for ARX order n = {order} (input delay {delay}, {parameters} \
         parameters): the regression has N = T - n - delay = {rows} rows but needs more rows than \
         parameters, i.e. at least {required} samples"
    )]
    TooFewSamples {
        order: usize,
        delay: usize,
        parameters: usize,
        samples: usize,
        rows: usize,
        required: usize,
    },
    /// The validation record cannot even supply the initial conditions of the model.
    #[error(
        "the validation record has {samples} samples but the order-{order} model needs more than \
         {initial} (its initial conditions) for a free-run comparison"
    )]
    ValidationTooShort {
        order: usize,
        samples: usize,
        initial: usize,
    },
    /// The regressor matrix is numerically rank deficient (e.g. constant or zero input).
    #[error(
        "the ARX regressor of order n = {order} is rank deficient: numerical rank {rank} of {columns} \
         columns (|R_jj| / max|R_ii| = {min_ratio:.3e} at column {column} ({column_name}) is below the \
         tolerance {tolerance:.3e}); the input is not persistently exciting of this order \
         (constant or zero input?) — no regularization is applied"
    )]
    RankDeficient {
        order: usize,
        rank: usize,
        columns: usize,
        column: usize,
        column_name: String,
        min_ratio: f64,
        tolerance: f64,
    },
    /// No order of the sweep satisfies the selection rule's requirements.
    #[error("order selection rule {rule} has no eligible order: {reason}")]
    NoEligibleOrder { rule: String, reason: String },
    /// An option has a value outside its allowed range.
    #[error("option {name} = {value} is not allowed: {allowed}")]
    InvalidOption {
        name: &'static str,
        value: String,
        allowed: String,
    },
    /// A CSV header lacks a required column.
    #[error("CSV header {header:?} has no column named {column:?}; expected columns k,u,y or u,y")]
    MissingColumn {
        column: &'static str,
        header: String,
    },
    /// A CSV line has the wrong number of fields.
    #[error("CSV line {line} has {found} fields but the header has {expected}")]
    RaggedRow {
        line: usize,
        expected: usize,
        found: usize,
    },
    /// The `k` column of a CSV file skips or repeats a sample.
    #[error("CSV line {line}, column \"k\": sample index {found} follows {previous}, expected {expected} (samples must be consecutive)", previous = expected - 1)]
    NonConsecutiveSample {
        line: usize,
        expected: i64,
        found: i64,
    },
    /// A CSV field is not a finite number.
    #[error("CSV line {line}, column {column:?}: {text:?} is not a finite number")]
    NotANumber {
        line: usize,
        column: String,
        text: String,
    },
    /// The CSV file is empty or has a header but no data.
    #[error("CSV input has no {what}")]
    EmptyCsv { what: &'static str },
    /// Reading or writing a file failed.
    #[error("I/O error on {path}: {message}")]
    Io { path: String, message: String },
    /// Conversion to the `lti` types failed.
    #[error("conversion of the ARX model to lti failed: {0}")]
    Lti(#[from] lti::LtiError),
}
