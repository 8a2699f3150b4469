//! Property: any `aeroctl` invocation from the random generator (`tests/fuzz/invocation.rs`)
//! exits 0 or with one stderr line naming a key, option or file — never a panic, an abort, a
//! run past the budget, or a partial output left behind. 48 seeded cases here (about 10 s);
//! `scripts/fuzz-cli.sh` runs 10⁴ (BENCHMARKS.md, "Bad-input fuzzing").

#[path = "fuzz/invocation.rs"]
mod invocation;

use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: None,
        rng_algorithm: proptest::test_runner::RngAlgorithm::ChaCha,
        // A fixed seed: the same 48 invocations on every run, so CI judges the change and not
        // the draw (the random 10⁴ of `scripts/fuzz-cli.sh` are where new invocations come from).
        rng_seed: proptest::test_runner::RngSeed::Fixed(20_261_225),
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_invocations_exit_cleanly(seed in any::<u64>()) {
        let dir = tempfile::tempdir().unwrap();
        let args = invocation::invocation(seed, dir.path());
        let exe = std::path::Path::new(env!("CARGO_BIN_EXE_aeroctl"));
        let verdict = invocation::run(exe, &args, dir.path());
        prop_assert!(
            verdict.is_clean(),
            "seed {seed}: aeroctl {}: {}: {verdict:?}",
            args.join(" "),
            verdict.class()
        );
    }
}
