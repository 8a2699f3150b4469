"""Every figure of the paper renders to a non-empty PNG with labelled axes (units included)."""

import re
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

import pytest

from aeroctl import plot

UNIT = re.compile(r"\(.+\)")


@pytest.mark.parametrize("name, fn, case", plot.FIGURES, ids=[f[0] for f in plot.FIGURES])
def test_figure_png_and_labels(results_dir, tmp_path, name, fn, case):
    fig = fn(results_dir, case=case)
    axes = fig.get_axes()
    assert axes
    for ax in axes:
        for label in (ax.get_xlabel(), ax.get_ylabel()):
            assert label and UNIT.search(label), f"{name}: axis label {label!r} names no unit"
        assert ax.has_data()
        if "ol_cl" in name or "locations" in name:
            texts = [t.get_text() for t in ax.get_legend().get_texts()]
            assert texts, name
            if "ol_cl" in name or "disturbance" in name:
                assert "open loop" in texts and any("closed loop" in t for t in texts), texts
    path = tmp_path / f"{name}.png"
    fig.savefig(path)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_module_renders_every_figure(results_dir, tmp_path):
    out = tmp_path / "png"
    p = subprocess.run([sys.executable, "-m", "aeroctl.plot", str(results_dir), "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    pngs = sorted(x.name for x in out.glob("*.png"))
    assert pngs == sorted(f"{n}.png" for n, _, _ in plot.FIGURES)
    assert all((out / n).stat().st_size > 10_000 for n in pngs)


def test_missing_folder_is_an_error(tmp_path):
    p = subprocess.run([sys.executable, "-m", "aeroctl.plot", str(tmp_path)], capture_output=True,
                       text=True)
    assert p.returncode == 1 and "no figure CSVs" in p.stderr
