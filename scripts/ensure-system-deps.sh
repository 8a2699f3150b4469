#!/usr/bin/env bash
# Installs the system libraries aeroctl links against when they are missing:
# OpenBLAS + gfortran runtime for Clarabel's SDP cone (hinf's `sdp` feature, see DESIGN.md).
# Debian/Ubuntu only; runs apt-get as root (or through sudo when available).
set -euo pipefail
pkgs=(pkg-config libopenblas-dev libgfortran-12-dev)
missing=()
for p in "${pkgs[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "installing system packages: ${missing[*]}" >&2
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    echo "error: need root (or sudo) to install ${missing[*]}" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq "${missing[@]}" >/dev/null
