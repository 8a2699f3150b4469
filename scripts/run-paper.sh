#!/usr/bin/env bash
# The main job on the built-in paper scenario (README, "Reproduce the paper").
# Installs the system libraries it needs, builds aeroctl in release mode and runs it.
# Extra arguments are passed to the subcommand, e.g. `scripts/run-paper.sh --json`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/ensure-system-deps.sh
cargo build --release --quiet -p sweep-cli
./target/release/aeroctl modes --case harmonic "$@"
./target/release/aeroctl flutter --case flutter "$@"
