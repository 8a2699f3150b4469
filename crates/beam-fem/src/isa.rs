//! Proof that the CPU runs AVX, for the `#[target_feature(enable = "avx")]` twins of the piston
//! kernels (same arithmetic, wider registers; the golden tests check identical bits).
//!
//! Calling a function compiled for a feature the CPU lacks is undefined behaviour, which is
//! why such a call is `unsafe`. An [`Avx`] can only be made by [`Avx::detect`], which asks the
//! CPU at run time (its field is private to this module), so code that holds one may make the
//! call: the dispatch is sound by construction, not by a convention about a `bool`.

/// The CPU executes AVX instructions (only [`Avx::detect`] makes one).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Avx(Proof);

/// Private: outside x86-64 it is uninhabited, so no `Avx` exists there.
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Proof;
#[cfg(not(target_arch = "x86_64"))]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Proof {}

impl Avx {
    /// `Some` when this CPU has AVX (detected once, then cached by std).
    pub(crate) fn detect() -> Option<Self> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx") {
            return Some(Avx(Proof));
        }
        None
    }
}
