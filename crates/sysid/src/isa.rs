//! Proof of the instruction set a TSQR kernel may be compiled for ([`crate::tall_skinny_qr`]:
//! the same arithmetic in each, checked bit for bit against the baseline).
//!
//! Calling a function compiled with `#[target_feature]` for a feature the CPU lacks is
//! undefined behaviour, which is why such a call is `unsafe`. An [`Isa`] other than the
//! baseline can only be obtained from [`Isa::detect`] or [`Isa::supported`], which ask the CPU
//! at run time (the field is private to this module), so a kernel handed an `Isa` may run the
//! matching twin: the dispatch is sound by construction, not by a convention about an enum.

/// An instruction set this CPU runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Isa(Kind);

/// Which instruction set an [`Isa`] proves (read with [`Isa::kind`]; a `Kind` alone proves
/// nothing).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    /// Whatever the compilation target guarantees (SSE2 on x86-64; `mul_add` is then a library
    /// call).
    Baseline,
    /// AVX2 with hardware FMA.
    #[cfg(target_arch = "x86_64")]
    Avx2,
    /// AVX-512F with hardware FMA.
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Isa {
    /// The compilation target's own instruction set: always available.
    pub(crate) fn baseline() -> Self {
        Isa(Kind::Baseline)
    }

    /// Every instruction set of this CPU, narrowest first (the baseline always).
    pub(crate) fn supported() -> Vec<Self> {
        #[allow(unused_mut)] // nothing to add outside x86-64
        let mut all = vec![Isa::baseline()];
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("fma") {
            if std::arch::is_x86_feature_detected!("avx2") {
                all.push(Isa(Kind::Avx2));
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                all.push(Isa(Kind::Avx512));
            }
        }
        all
    }

    /// The widest one this CPU has.
    pub(crate) fn detect() -> Self {
        *Isa::supported()
            .last()
            .expect("the baseline is always supported")
    }

    pub(crate) fn kind(self) -> Kind {
        self.0
    }
}
