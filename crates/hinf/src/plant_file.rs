//! Plant files for `aeroctl hinfsyn --plant FILE.json`: lti's state-space file
//! ([`lti::StateSpaceFile`]: `{ "A": [[..]], "B": .., "C": .., "D": .., "dt": 0.005 }`, matrices
//! row-major, `dt = 0` for continuous time; the lower-case keys of older files are read too).
//! Other keys (`nmeas`, `source`, notes) are ignored.

use crate::{hinfsyn, HinfError, HinfsynOptions, HinfsynResult};

/// A generalized plant as stored in JSON.
pub type PlantFile = lti::StateSpaceFile;

/// Parse a plant file and run [`hinfsyn()`](crate::hinfsyn()) on it; any problem with the file
/// is a [`HinfError::PlantFile`].
pub fn hinfsyn_from_json(
    text: &str,
    nmeas: usize,
    ncon: usize,
    opts: &HinfsynOptions,
) -> Result<HinfsynResult, HinfError> {
    let reason = |e: lti::LtiError| HinfError::PlantFile {
        reason: e.to_string(),
    };
    let sys = PlantFile::from_json(text)
        .and_then(|f| f.to_state_space())
        .map_err(reason)?;
    hinfsyn(&sys, nmeas, ncon, opts)
}
