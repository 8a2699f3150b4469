"""Shared fixtures: the `aeroctl` CLI (the reference the bindings must agree with, number for
number) and one `reproduce` folder for the plotting tests."""

import json
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _cli_path() -> Path:
    env = os.environ.get("AEROCTL_CLI")
    if env:
        return Path(env)
    for profile in ("release", "debug"):
        p = ROOT / "target" / profile / "aeroctl"
        if p.exists():
            return p
    subprocess.run(["cargo", "build", "-p", "sweep-cli"], cwd=ROOT, check=True)
    return ROOT / "target" / "debug" / "aeroctl"


@pytest.fixture(scope="session")
def cli():
    """Run the CLI; ``cli(args)`` returns stdout, ``cli(args, json=True)`` the parsed JSON,
    ``cli(args, check=False)`` the CompletedProcess."""
    exe = _cli_path()

    def run(args, json_out=False, check=True):
        args = [str(a) for a in args]
        if json_out:
            args.append("--json")
        p = subprocess.run([str(exe), *args], capture_output=True, text=True, cwd=ROOT)
        if not check:
            return p
        assert p.returncode == 0, f"aeroctl {' '.join(args)} failed: {p.stderr}"
        return json.loads(p.stdout) if json_out else p.stdout

    return run


@pytest.fixture(scope="session")
def results_dir(tmp_path_factory):
    """One full `reproduce` run (both paper cases) through the Python API."""
    import aeroctl

    out = tmp_path_factory.mktemp("results")
    aeroctl.reproduce(out)
    return out
