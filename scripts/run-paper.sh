#!/usr/bin/env bash
# The main job on the built-in paper scenarios (README, first command): reproduces both cases of
# the paper end to end and writes results/report.md with its figures (SVG, embedded in the
# report), results/results.json and the CSV behind every figure; then the envelope section
# (results/envelope/report.md).
# Installs the system libraries it needs, builds aeroctl in release mode (cargo's progress is
# shown: the first build compiles the workspace and its dependencies) and runs it.
# Extra arguments go to `aeroctl reproduce`, e.g. `scripts/run-paper.sh --case harmonic`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/ensure-system-deps.sh
echo "==> building aeroctl (cargo build --release -p sweep-cli)" >&2
cargo build --release -p sweep-cli
echo "==> aeroctl reproduce --out results $*" >&2
./target/release/aeroctl reproduce --out results "$@"
if [ $# -eq 0 ]; then
  # Beyond the paper (issue 26): flutter control over λ ∈ [0, 750] — the placement limits, the
  # near-limit design, the gain schedule and the λ ramp on the nonlinear FEM.
  echo "==> aeroctl reproduce --case envelope --out results/envelope" >&2
  ./target/release/aeroctl reproduce --case envelope --out results/envelope
fi
echo "==> results/report.md (open it in a Markdown viewer: the figures are embedded);" \
  "\`cargo install --path crates/sweep-cli --locked\` puts aeroctl on PATH" >&2
