#!/usr/bin/env bash
# The main job on the built-in paper scenarios (README, first command): reproduces both cases of
# the paper end to end and writes results/report.md, results/results.json and the figure CSVs.
# Installs the system libraries it needs, builds aeroctl in release mode and runs it.
# Extra arguments go to `aeroctl reproduce`, e.g. `scripts/run-paper.sh --case harmonic`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/ensure-system-deps.sh
cargo build --release --quiet -p sweep-cli
./target/release/aeroctl reproduce --out results "$@"
