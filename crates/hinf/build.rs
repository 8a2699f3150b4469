//! Links the system OpenBLAS (BLAS + LAPACK) that Clarabel's PSD cone calls when the `sdp`
//! feature is on.
//!
//! Clarabel's own `sdp-openblas` feature goes through `openblas-src`, whose build script
//! depends on `openblas-build` and with it an HTTP/TLS client (ureq → rustls → aws-lc-sys, a
//! CMake C build) even when only the system library is used. The `blas`/`lapack` crates only
//! declare the Fortran symbols, so one pkg-config probe here is all the linking needs.
//! `statik(true)` asks for the static archive, but pkg-config links system-directory libraries
//! dynamically, so on Debian the binary needs libopenblas0 at run time and maturin copies
//! libopenblas, libgfortran and libquadmath into the wheel (its repair step needs patchelf).

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var_os("CARGO_FEATURE_SDP").is_none() {
        return;
    }
    if let Err(e) = pkg_config::Config::new()
        .statik(true)
        .cargo_metadata(true)
        .probe("openblas")
    {
        // A build script's only error channel: cargo prints this and stops the build.
        panic!(
            "hinf feature `sdp` needs the system OpenBLAS and the gfortran runtime \
             (Debian: apt-get install pkg-config libopenblas-dev libgfortran-12-dev, or run \
             scripts/ensure-system-deps.sh), or build without it (--no-default-features): {e}"
        );
    }
}
