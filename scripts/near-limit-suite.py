#!/usr/bin/env python3
"""Issue 26, item 2: the `flutter-near-limit` preset on a seeded suite of flow conditions and
placements that no test uses.

For each case (μ, M∞, x_c, x*) drawn with a fixed seed, at λ = 600: `aeroctl design --case
flutter-near-limit` (its ‖S‖∞, ‖T‖∞, disk margin on the full linearized FEM and the ratios to the
full model's Blaschke bounds, from design.json), then `aeroctl simulate` of that controller and of
the open loop on the nonlinear FEM: suppressed when max |y| over the last half of the record is
below 1 % of the open-loop limit-cycle amplitude and below 10 % at any time (issue 15's measure,
`structural::suppression`). Prints one row per case and the median and worst of each measure.

    python3 scripts/near-limit-suite.py [--aeroctl target/debug/aeroctl] [--cases 10] [--seed 26]

With --envelope, item 3 instead: per case, the order-8 fixed-order design of the preset over
aero.lambda = 0, 100, 180, 300, 400 (--iterations, default 20000), checked on the full linearized FEM at
λ = 0, 5, ..., 400 (design.json's envelope): unstable points, largest spectral radius, largest
‖S‖∞ over [0, 300] and over [0, 400]. --values sets the design values (comma-separated);
--refinement N adds synthesis.envelope_refinement = N (the worst check point joins the design
models, at most N times) and reports the rounds run and whether the refinement converged;
--set KEY=VALUE (repeatable) adds an override to every case's design.
Each case's controller is then simulated on the nonlinear FEM at λ = 100, 250, 400 (`aeroctl
simulate`, the scenario's record and impulse): it decays when max |y| over the last tenth of the
record is below 1 % of max |y| over the whole record, the judgement of `aeroctl reproduce --case
envelope` (`reproduce/envelope.rs::nonlinear_decay`); the column is that ratio per λ.
A case meets issue 26's target when it is stable at every check point with ‖S‖∞ ≤ 10 over
[0, 400] and ≤ 6 over [0, 300], and decays at the three λ on the nonlinear FEM.

    python3 scripts/near-limit-suite.py --aeroctl target/release/aeroctl --cases 6 --envelope \
        --values 0,100,200,300,400 --refinement 8

(BENCHMARKS.md's figures; a refined envelope chooses its reduced models itself, tolerance 1e-4
and round 1 also started from a first design on the 1e-3 models, and its search budget, 20000
iterations: `sweep_cli::config::envelope_defaults`).
"""

import argparse
import csv
import json
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        return None, p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "failed"
    return p.stdout, None


def cases(n, seed):
    rng = random.Random(seed)
    out = [(0.1, 8.0, 1.0, 1.0), (0.1, 8.0, 0.5, 0.5), (0.1, 8.0, 1.0, 0.9)]
    while len(out) < n:
        out.append(
            (
                round(rng.uniform(0.02, 0.3), 3),
                round(rng.uniform(3.0, 12.0), 2),
                rng.choice([0.6, 0.7, 0.8, 0.9, 1.0]),
                rng.choice([0.5, 0.6, 0.7, 0.8, 0.9, 1.0]),
            )
        )
    return out


def num(x, spec):
    return "   n/a" if x is None else format(x, spec)


def peak(path, first):
    y = [abs(float(r["y"])) for r in csv.DictReader(open(path))]
    return max(y[first:]) if y else float("nan"), len(y)


def one(aeroctl, mu, mach, xc, xs, work):
    sets = [
        f"aero.mu={mu}",
        f"aero.mach={mach}",
        f"actuator.location={xc}",
        f"sensor.location={xs}",
    ]
    args = [a for s in sets for a in ("--set", s)]
    d = work / "design"
    _, err = run([aeroctl, "design", "--case", "flutter-near-limit", *args, "--out", str(d)])
    if err:
        return {"error": err}
    f = json.load(open(d / "design.json"))["full_model"]
    row = {
        "S": f["sensitivity_peak"],
        "S_ratio": f["sensitivity_ratio"],
        "T_ratio": f["complementary_ratio"],
        "disk_margin": f["disk_margin"],
        "stable": f["stable"],
    }
    sim = ["simulate", "--case", "flutter", *args, "--set", "simulation.samples=4000"]
    _, err = run([aeroctl, *sim, "--out", str(work / "ol")])
    if err:
        return {**row, "error": err}
    ol, n = peak(work / "ol" / "simulate.csv", 3000)
    _, err = run([aeroctl, *sim, "--controller", str(d / "controller.json"), "--out", str(work / "cl")])
    if err:
        return {**row, "error": err}
    last, _ = peak(work / "cl" / "simulate.csv", n // 2)
    every, _ = peak(work / "cl" / "simulate.csv", 0)
    row.update(lco=ol, last_half=last / ol, any_time=every / ol)
    row["suppressed"] = row["last_half"] < 0.01 and row["any_time"] < 0.10
    return row


def envelope_sets(values, refinement, iterations):
    """The --set overrides of the envelope design: `values` the design λ, `refinement` rounds,
    `iterations` the fixed-order search's budget per start and phase."""
    over = ",".join(f"{float(v)!r}" for v in values)
    sets = [
        "synthesis.method=fixed-order",
        "synthesis.controller_order=8",
        f'synthesis.robust_over={{"aero.lambda"=[{over}]}}',
        "synthesis.envelope_step=5",
        f"synthesis.fixed_order.max_iterations={iterations}",
    ]
    if refinement:
        sets.append(f"synthesis.envelope_refinement={refinement}")
    return sets


# Item 3 asks the envelope controller to hold on the nonlinear FEM here
# (`reproduce::envelope::NONLINEAR_LAMBDAS`), judged as `reproduce/envelope.rs::nonlinear_decay`
# does: the impulse response decays when max |y| over the last tenth of the record is below
# DECAY_FRACTION of max |y| over the whole record (and finite).
NONLINEAR_LAMBDAS = (100, 250, 400)
DECAY_FRACTION = 0.01


def tail_ratio(path):
    """max |y| over the last tenth of the record over max |y| over all of it (inf: not finite)."""
    y = [abs(float(r["y"])) for r in csv.DictReader(open(path))]
    whole, tail = max(y), max(y[len(y) - len(y) // 10:])
    finite = all(v == v and v != float("inf") for v in y)
    return tail / whole if finite and whole > 0 else float("inf")


def nonlinear_decay(aeroctl, physical, controller, work):
    """Per λ of NONLINEAR_LAMBDAS: the tail ratio of the closed loop on the nonlinear FEM, or the
    error of the simulation (the scenario's own record and impulse, as `reproduce` runs it)."""
    out = {}
    for lam in NONLINEAR_LAMBDAS:
        sets = [*physical, f"aero.lambda={lam}"]
        args = [a for s in sets for a in ("--set", s)]
        o = work / f"nl{lam}"
        _, err = run([aeroctl, "simulate", "--case", "flutter-near-limit", *args,
                      "--controller", str(controller), "--out", str(o)])
        out[lam] = float("inf") if err else tail_ratio(o / "simulate.csv")
    return out


def envelope(aeroctl, mu, mach, xc, xs, work, extra):
    physical = [f"aero.mu={mu}", f"aero.mach={mach}", f"actuator.location={xc}",
                f"sensor.location={xs}"]
    sets = [*physical, *extra]
    args = [a for s in sets for a in ("--set", s)]
    d = work / "design"
    _, err = run([aeroctl, "design", "--case", "flutter-near-limit", *args, "--out", str(d),
                  "--yes", "--allow-unstable-full-model"])
    if err:
        return {"error": err}
    design = json.load(open(d / "design.json"))
    pts = design["envelope"]["points"]
    inf = float("inf")
    s = lambda p: inf if p["sensitivity_peak"] is None else p["sensitivity_peak"]
    row = {
        "unstable": sum(not p["stable"] for p in pts),
        "radius": max(p["closed_loop_radius"] for p in pts),
        "S300": max(s(p) for p in pts if float(p["value"]) <= 300),
        "S400": max(s(p) for p in pts),
    }
    row["linear"] = row["unstable"] == 0 and row["S400"] <= 10 and row["S300"] <= 6
    r = design.get("refinement")
    row["rounds"] = len(r["rounds"]) if r else 1
    row["converged"] = r["converged"] if r else None
    row["decay"] = nonlinear_decay(aeroctl, physical, d / "controller.json", work)
    row["decay_worst"] = max(row["decay"].values())
    row["decays"] = row["decay_worst"] < DECAY_FRACTION
    row["target"] = row["linear"] and row["decays"]
    return row


def each_case(a, header, evaluate, render):
    """Evaluate every case of the suite, print its row (`render`, or the error), return the rows."""
    rows = []
    print(header, flush=True)
    for mu, mach, xc, xs in cases(a.cases, a.seed)[a.skip:]:
        with tempfile.TemporaryDirectory() as t:
            r = evaluate(a.aeroctl, mu, mach, xc, xs, Path(t))
            if a.keep:
                # keep the case's design.json and controller.json
                dest = Path(a.keep) / f"{mu}-{mach}-{xc}-{xs}"
                if (Path(t) / "design").exists():
                    shutil.copytree(Path(t) / "design", dest, dirs_exist_ok=True)
        rows.append(r)
        print(f"{mu:<6} {mach:<5} {xc:<4} {xs:<4} |", render(r), flush=True)
    return rows


def envelope_suite(a):
    def render(r):
        if "error" in r:
            return f"design failed: {r['error']}"
        nl = "  ".join(f"{r['decay'][lam]:.1e}" for lam in NONLINEAR_LAMBDAS)
        return (
            f"{r['unstable']:8d}  {r['radius']:.6f}  {r['S300']:17.3f}  {r['S400']:7.3f} | "
            f"{r['rounds']:6d}  {r['converged']!s:9} | {nl}  {r['decays']!s:6} | {r['target']}"
        )

    extra = envelope_sets([float(v) for v in a.values.split(",")], a.refinement, a.iterations)
    extra += a.set
    print("design:", " ".join(extra))
    lams = "  ".join(f"λ={lam:<5}" for lam in NONLINEAR_LAMBDAS)
    header = (
        "mu     M     x_c  x*   | unstable  max radius  max ||S|| [0,300]  [0,400]  "
        f"| rounds  converged | tail/peak {lams} decays | target"
    )
    evaluate = lambda *c: envelope(*c, extra)
    rows = each_case(a, header, evaluate, render)
    done = [r for r in rows if "error" not in r]
    if done:
        for k in ("S300", "S400", "radius", "decay_worst"):
            v = [r[k] for r in done]
            print(f"{k}: median {statistics.median(v):.4g}, worst {max(v):.4g}")
        print(f"stable at all 81 points: {sum(r['unstable'] == 0 for r in done)} of {len(done)}")
        print(f"||S|| on target (stable, <= 10 on [0,400], <= 6 on [0,300]): "
              f"{sum(r['linear'] for r in done)} of {len(done)}")
        print(f"decays on the nonlinear FEM at every λ of {NONLINEAR_LAMBDAS}: "
              f"{sum(r['decays'] for r in done)} of {len(done)}")
        print(f"meets the target (both): {sum(r['target'] for r in done)} of {len(done)}")
    print(f"failed: {len(rows) - len(done)} of {len(rows)}")


def render_near_limit(r):
    if "error" in r and "S" not in r:
        return f"design refused: {r['error']}"
    tail = (
        f" {r['lco']:.2e}  {r['last_half']:.2e}   {r['any_time']:.2e}  {r['suppressed']}"
        if "lco" in r
        else f" simulation failed: {r.get('error')}"
    )
    return (
        f"{num(r['S'], '7.3f')} {num(r['S_ratio'], '7.3f')} {num(r['T_ratio'], '7.3f')} "
        f"{num(r['disk_margin'], '.3f')} |" + tail
    )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--aeroctl", default="target/debug/aeroctl")
    ap.add_argument("--cases", type=int, default=10)
    ap.add_argument("--seed", type=int, default=26)
    ap.add_argument("--envelope", action="store_true")
    ap.add_argument("--values", default="0,100,180,300,400", help="--envelope: design λ")
    ap.add_argument("--refinement", type=int, default=0, help="--envelope: refinement rounds")
    ap.add_argument("--iterations", type=int, default=20000,
                    help="--envelope: synthesis.fixed_order.max_iterations (a refined envelope's "
                    "own default; 3000 until session 16)")
    ap.add_argument("--set", action="append", default=[], help="--envelope: one more override")
    ap.add_argument("--keep", help="a folder to keep each case's design in")
    ap.add_argument("--skip", type=int, default=0,
                    help="leave out the first SKIP cases (to extend a suite already run)")
    a = ap.parse_args()
    if a.envelope:
        return envelope_suite(a)
    header = "mu     M     x_c  x*   | ||S||   S/bound T/bound disk  | LCO (m)   last half  any time  suppressed"
    rows = each_case(a, header, one, render_near_limit)
    done = [r for r in rows if r.get("S_ratio") is not None]
    if done:
        ratios = [r["S_ratio"] for r in done]
        print(f"S/bound: median {statistics.median(ratios):.3f}, worst {max(ratios):.3f} over {len(done)} designs")
        sim = [r for r in done if "last_half" in r]
        if sim:
            lh = [r["last_half"] for r in sim]
            print(
                f"last half / LCO: median {statistics.median(lh):.2e}, worst {max(lh):.2e}; "
                f"suppressed {sum(r['suppressed'] for r in sim)} of {len(sim)}"
            )
    print(f"refused or failed: {len(rows) - len(done)} of {len(rows)}")


if __name__ == "__main__":
    sys.exit(main())
