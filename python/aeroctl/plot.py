"""The paper's figures, redrawn from an ``aeroctl reproduce`` output folder.

Every function takes the folder (``results/``) and returns a :class:`matplotlib.figure.Figure`
built without pyplot, so it works under any backend (Agg included) and in threads. Every axis
label names its unit. ``python -m aeroctl.plot results/`` renders all figures to PNG.

Figures (paper §IV): RMSE vs ARX order, the weights' Bode magnitude, open- vs closed-loop tip
response, actuator-location and disturbance-location comparisons (harmonic case), the FFT of
the tip response, open- vs closed-loop response and actuator locations (flutter case), the
open and closed loop under each alternative reading of the flutter case, and the linear-flutter
eigenvalue trace.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from pathlib import Path
from typing import Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
from matplotlib.figure import Figure

__all__ = [
    "read_csv",
    "rmse_vs_order",
    "weights_bode",
    "ol_vs_cl",
    "actuator_locations",
    "disturbance_locations",
    "flutter_fft",
    "flutter_readings",
    "flutter_eigenvalue_trace",
    "FIGURES",
    "render_all",
    "main",
]

PathLike = Union[str, os.PathLike]

#: Open loop (solid red) and closed loop (dashed blue) stay distinguishable even where they
#: coincide, and in grey print.
OPEN_LOOP = dict(color="tab:red", linestyle="-", linewidth=1.0, alpha=0.9)
CLOSED_LOOP = dict(color="tab:blue", linestyle="--", linewidth=1.2, alpha=0.8)
#: Tip deflection is plotted in mm (the paper's unit); the CSVs are in m.
MM = 1e3


def read_csv(path: PathLike) -> Dict[str, np.ndarray]:
    """A CSV written by ``aeroctl reproduce`` as ``{column: float64 array}``."""
    path = Path(path)
    with path.open() as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2, dtype=np.float64)
    if data.shape[1] != len(header):
        raise ValueError(f"{path}: {data.shape[1]} columns but header names {len(header)}")
    return {name: data[:, i] for i, name in enumerate(header)}


def _csv(results: PathLike, name: str) -> Dict[str, np.ndarray]:
    return read_csv(Path(results) / name)


def _title(case: str) -> str:
    return {"harmonic": "harmonic disturbance (§IV.A)", "flutter": "flutter (§IV.B)"}.get(case, case)


def _figure(rows: int = 1, cols: int = 1, size: Tuple[float, float] = (6.4, 4.0)):
    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    return fig, axes


def rmse_vs_order(results: PathLike, case: str = "harmonic") -> Figure:
    """One-step RMSE J and validation RMSE of the ARX models vs order (paper Figs. 3, 12);
    orders with an unstable model are crossed (the paper treats them as J = ∞)."""
    d = _csv(results, f"{case}_rmse_vs_order.csv")
    fig, ax = _figure()
    ax = ax[0, 0]
    order = d["order"]
    ax.semilogy(order, d["one_step_rmse_m"], "o-", label="one-step RMSE J (estimation)")
    if np.isfinite(d["validation_rmse_m"]).any():
        ax.semilogy(order, d["validation_rmse_m"], "s--", label="RMSE on validation record")
    unstable = d["stable"] < 0.5
    if unstable.any():
        ax.semilogy(order[unstable], d["one_step_rmse_m"][unstable], "kx", markersize=10,
                    label="unstable model")
    ax.set_xlabel("ARX model order n (-)")
    ax.set_ylabel("RMSE of tip deflection (m)")
    ax.set_xticks(order)
    ax.set_title(f"identification: RMSE vs order, {_title(case)}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return fig


def weights_bode(results: PathLike, case: str = "harmonic") -> Figure:
    """Magnitude of the performance weight W_y and the control weight W_u up to Nyquist
    (paper Figs. 4, 13)."""
    d = _csv(results, f"{case}_weights_bode.csv")
    fig, ax = _figure()
    ax = ax[0, 0]
    db = lambda m: 20.0 * np.log10(m)  # noqa: E731
    ax.semilogx(d["frequency_hz"], db(d["wy_magnitude"]), label="$W_y$ (output)")
    ax.semilogx(d["frequency_hz"], db(d["wu_magnitude"]), "--", label="$W_u$ (control)")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("magnitude (dB)")
    ax.set_title(f"weights, {_title(case)}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return fig


def _time_axis(ax, title: str) -> None:
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("tip deflection w(L, t) (mm)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper right")


def ol_vs_cl(results: PathLike, case: str = "harmonic") -> Figure:
    """Open- vs closed-loop tip deflection on the nonlinear FEM (paper Figs. 5, 14), with the
    last 5 % of the record enlarged on the right so that the individual oscillations (and an
    open and a closed loop of similar amplitude) can be told apart."""
    d = _csv(results, f"{case}_ol_cl.csv")
    fig = Figure(figsize=(9.0, 4.0), layout="constrained")
    full, zoom = fig.subplots(1, 2, gridspec_kw={"width_ratios": [3, 1]})
    t = d["t_s"]
    tail = t >= t[0] + 0.95 * (t[-1] - t[0])
    for ax, sel in ((full, slice(None)), (zoom, tail)):
        ax.plot(t[sel], MM * d["y_open_loop_m"][sel], label="open loop", **OPEN_LOOP)
        if np.isfinite(d["y_closed_loop_m"]).any():
            ax.plot(t[sel], MM * d["y_closed_loop_m"][sel], label="closed loop (H∞)",
                    **CLOSED_LOOP)
    _time_axis(full, f"open vs closed loop, {_title(case)}")
    _time_axis(zoom, "last 5 % of the record")
    return fig


def actuator_locations(results: PathLike, case: str = "harmonic") -> Figure:
    """Closed-loop tip deflection with the actuator at x_c = 0.9, 0.7, 0.5 m (paper Figs. 6, 15)."""
    d = _csv(results, f"{case}_actuator_locations.csv")
    fig, ax = _figure(size=(7.0, 4.0))
    ax = ax[0, 0]
    for name, y in d.items():
        m = re.fullmatch(r"y_xc_([0-9.]+)_m", name)
        if m and np.isfinite(y).any():
            ax.plot(d["t_s"], MM * y, linewidth=1.0, label=f"closed loop, $x_c$ = {m.group(1)} m")
    _time_axis(ax, f"actuator locations, {_title(case)}")
    return fig


def disturbance_locations(results: PathLike, case: str = "harmonic") -> Figure:
    """Open vs closed loop for the disturbance on each interval (ℓ1, ℓ2) (paper Fig. 7)."""
    d = _csv(results, f"{case}_disturbance_locations.csv")
    spans: List[Tuple[str, str]] = []
    for name in d:
        m = re.fullmatch(r"y_ol_([0-9.]+)_([0-9.]+)_m", name)
        if m:
            spans.append((m.group(1), m.group(2)))
    rows = max(1, len(spans))
    fig, axes = _figure(rows, 1, size=(7.0, 1.9 * rows + 0.6))
    for ax, (l1, l2) in zip(axes[:, 0], spans):
        ax.plot(d["t_s"], MM * d[f"y_ol_{l1}_{l2}_m"], label="open loop", **OPEN_LOOP)
        cl = d[f"y_cl_{l1}_{l2}_m"]
        if np.isfinite(cl).any():
            ax.plot(d["t_s"], MM * cl, label="closed loop", **CLOSED_LOOP)
        ax.set_xlabel("time t (s)")
        ax.set_ylabel("w(L, t) (mm)")
        ax.set_title(f"disturbance on ({l1}, {l2}) m", fontsize="medium")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize="small")
    fig.suptitle(f"disturbance locations, {_title(case)}")
    return fig


def flutter_fft(results: PathLike, case: str = "flutter") -> Figure:
    """Single-sided amplitude spectrum of the tip response in the identification experiment
    (paper Fig. 11: the dominant flutter frequency)."""
    d = _csv(results, f"{case}_fft.csv")
    fig, ax = _figure()
    ax = ax[0, 0]
    f, a = d["frequency_hz"], d["amplitude_m"]
    ax.plot(f, MM * a, linewidth=1.0)
    above = f > 1.0
    if above.any():
        k = np.flatnonzero(above)[np.argmax(a[above])]
        ax.axvline(f[k], color="k", linestyle=":", linewidth=0.8)
        ax.annotate(f"{f[k]:.1f} Hz", (f[k], MM * a[k]), textcoords="offset points", xytext=(6, -4))
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("amplitude of w(L, t) (mm)")
    ax.set_title(f"FFT of the tip response, {_title(case)}")
    ax.grid(True, alpha=0.3)
    return fig


def _reading_labels(results: PathLike, case: str) -> Dict[str, str]:
    """``id -> label`` of the alternative readings in ``results.json`` (empty if absent)."""
    try:
        data = json.loads((Path(results) / "results.json").read_text())
    except (OSError, ValueError):
        return {}
    for c in data.get("cases", []):
        if c.get("case") == case:
            return {a["id"]: a["label"] for a in c["stages"].get("alternative_readings", [])}
    return {}


def flutter_readings(results: PathLike, case: str = "flutter") -> Figure:
    """Open vs closed loop under each alternative reading of §IV.B (λ convention,
    linear-regime identification, W_y scaling): the paper's OL/CL flutter figure (Fig. 14) for
    every reading, one panel each, titled with the reading (from ``results.json``)."""
    d = _csv(results, f"{case}_readings_ol_cl.csv")
    ids = [k[2:-len("_open_loop_m")] for k in d if k.startswith("y_") and k.endswith("_open_loop_m")]
    labels = _reading_labels(results, case)
    cols = 2
    rows = max(1, -(-len(ids) // cols))
    fig, axes = _figure(rows, cols, size=(10.0, 3.2 * rows))
    t = d["t_s"]
    for ax, rid in zip(axes.flat, ids):
        ax.plot(t, MM * d[f"y_{rid}_open_loop_m"], label="open loop", **OPEN_LOOP)
        cl = d[f"y_{rid}_closed_loop_m"]
        if np.isfinite(cl).any():
            ax.plot(t, MM * cl, label="closed loop (H∞)", **CLOSED_LOOP)
        _time_axis(ax, labels.get(rid, rid))
        ax.title.set_fontsize("small")
    for ax in list(axes.flat)[len(ids):]:
        ax.remove()
    return fig


def flutter_eigenvalue_trace(results: PathLike, case: str = "flutter") -> Figure:
    """Linear flutter analysis: frequency and real part of the aeroelastic eigenvalues vs the
    dynamic pressure λ; flutter where a real part crosses zero (modes 1 and 2 coalesce).

    Eigenvalues are drawn as points, not lines: the CSV numbers them by sorted order at each λ,
    which swaps across a coalescence, so connecting equal numbers would zigzag.
    """
    d = _csv(results, f"{case}_eigenvalue_trace.csv")
    fig, axes = _figure(2, 1, size=(6.4, 6.0))
    top, bottom = axes[0, 0], axes[1, 0]
    # Rows with closed_loop = 1 are the sampled closed loop of the model-based design.
    closed = d["closed_loop"] == 1 if "closed_loop" in d else np.zeros_like(d["lambda"], bool)
    if closed.any():
        lam_c, re_c = d["lambda"][closed], d["real_rad_s"][closed]
        f_c = np.abs(d["imag_rad_s"][closed]) / (2 * np.pi)
        for ax, y in ((top, f_c), (bottom, re_c)):
            ax.plot(lam_c, y, "x", color="tab:green", markersize=3,
                    label="closed loop (model-based H∞)")
    upper = (d["imag_rad_s"] >= 0.0) & ~closed
    lam, re_, f_hz = d["lambda"][upper], d["real_rad_s"][upper], d["imag_rad_s"][upper] / (2 * np.pi)
    unstable = re_ > 0.0
    for ax, y in ((top, f_hz), (bottom, re_)):
        ax.plot(lam[~unstable], y[~unstable], ".", color="tab:blue", markersize=3,
                label="stable eigenvalue")
        if unstable.any():
            ax.plot(lam[unstable], y[unstable], ".", color="tab:red", markersize=4,
                    label="Re(s) > 0 (flutter)")
            ax.axvline(lam[unstable].min(), color="k", linestyle=":", linewidth=0.8)
        ax.set_xlabel("dynamic pressure λ (-)")
        ax.grid(True, alpha=0.3)
    bottom.axhline(0.0, color="k", linewidth=0.8)
    top.set_ylabel("frequency Im(s)/2π (Hz)")
    bottom.set_ylabel("real part Re(s) (1/s)")
    top.legend(fontsize="small", loc="upper left")
    top.set_title("linear flutter: eigenvalue trace")
    return fig


#: (PNG name, function, case) for every figure a full ``reproduce`` folder supports.
FIGURES: Sequence[Tuple[str, Callable[..., Figure], str]] = (
    ("harmonic_rmse_vs_order", rmse_vs_order, "harmonic"),
    ("harmonic_weights_bode", weights_bode, "harmonic"),
    ("harmonic_ol_cl", ol_vs_cl, "harmonic"),
    ("harmonic_actuator_locations", actuator_locations, "harmonic"),
    ("harmonic_disturbance_locations", disturbance_locations, "harmonic"),
    ("flutter_fft", flutter_fft, "flutter"),
    ("flutter_rmse_vs_order", rmse_vs_order, "flutter"),
    ("flutter_weights_bode", weights_bode, "flutter"),
    ("flutter_ol_cl", ol_vs_cl, "flutter"),
    ("flutter_actuator_locations", actuator_locations, "flutter"),
    ("flutter_readings_ol_cl", flutter_readings, "flutter"),
    ("flutter_eigenvalue_trace", flutter_eigenvalue_trace, "flutter"),
)


def render_all(results: PathLike, out: Optional[PathLike] = None, dpi: int = 120) -> List[Path]:
    """Render every figure whose CSV is in ``results`` to ``out/NAME.png`` (default: the
    results folder itself); returns the PNG paths. A folder of one case renders that case."""
    results = Path(results)
    out = Path(out) if out is not None else results
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, fn, case in FIGURES:
        if not (results / f"{name}.csv").exists():
            continue
        fig = fn(results, case=case)
        path = out / f"{name}.png"
        fig.savefig(path, dpi=dpi)
        written.append(path)
    if not written:
        raise FileNotFoundError(f"{results}: no figure CSVs of `aeroctl reproduce` found")
    return written


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m aeroctl.plot",
        description="Render every figure of an `aeroctl reproduce` output folder to PNG.",
    )
    p.add_argument("results", help="the folder `aeroctl reproduce --out` wrote")
    p.add_argument("--out", help="where to write the PNGs (default: the results folder)")
    p.add_argument("--dpi", type=int, default=120)
    a = p.parse_args(argv)
    try:
        paths = render_all(a.results, a.out, a.dpi)
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
