"""Throughput of the Dask executor against the rayon one, side by side (BENCHMARKS.md, "Sweeps
on Dask").

    python python/benchmarks/dask_vs_rayon.py [--samples 1500] [--repeats 3] [--aeroctl PATH]

Needs the wheel with the dask extra installed and the release CLI built
(`cargo build --release -p sweep-cli`). Measures, on the same 32 simulate cases:

1. per-case cost (one `run_case` in this process);
2. `aeroctl sweep --jobs 2` wall time (the rayon executor, a fresh process);
3. the Dask executor on a running 2-worker LocalCluster (processes, 1 thread each, TCP on
   loopback) for several chunk sizes, and the cluster's start-up time on its own;
4. Dask's per-task overhead: tasks that run no case (the version check and plan decoding of
   `run_chunk` only), submitted the way the executor submits them;
then prints a Markdown table. Each figure is the median of `--repeats` runs (minimum and maximum
beside it); the load (`os.getloadavg`) is printed next to the figures.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import distributed

import aeroctl
from aeroctl import cluster as aero_cluster

ROOT = Path(__file__).resolve().parents[2]
GRID = ["actuator.location=0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0", "disturbance.scale=1,2,3,4"]


def timed(f, repeats):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), min(ts), max(ts)


def fmt(t):
    med, lo, hi = t
    return f"{med:.3f} s ({lo:.3f}-{hi:.3f})"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=1500)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--aeroctl", default=str(ROOT / "target" / "release" / "aeroctl"))
    ap.add_argument("--chunks", default="1,2,4,8,16")
    args = ap.parse_args()
    over = [f"simulation.samples={args.samples}"]
    sc = aeroctl.Scenario("harmonic", over)
    plan = aeroctl.grid_cases(GRID, sc, "simulate")
    assert len(plan) == 32
    print(f"load before: {os.getloadavg()}")

    case = timed(lambda: aeroctl.run_case(sc, plan[0], "simulate"), args.repeats)
    print(f"one case (run_case, this process): {fmt(case)}")

    tmp = Path(tempfile.mkdtemp())
    cli = [args.aeroctl, "sweep", "--stage", "simulate", "--set", over[0]]
    for g in GRID:
        cli += ["--grid", g]

    def rayon():
        out = tmp / "rayon.jsonl"
        out.unlink(missing_ok=True)
        subprocess.run(cli + ["--jobs", "2", "--out", str(out)], check=True, capture_output=True)

    rayon_t = timed(rayon, args.repeats)
    print(f"aeroctl sweep --jobs 2: {fmt(rayon_t)}")
    reference = (tmp / "rayon.jsonl").read_bytes()

    def start_cluster():
        c = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                     host="127.0.0.1", dashboard_address=":0")
        cl = distributed.Client(c)
        cl.close()
        c.close()

    startup = timed(start_cluster, args.repeats)
    print(f"LocalCluster(2 processes) start + stop: {fmt(startup)}")

    rows = []
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=":0") as c, \
            distributed.Client(c) as client:
        client.run(lambda: __import__("aeroctl"))  # import the wheel on the workers once
        for chunk in [int(x) for x in args.chunks.split(",")]:
            def dask():
                out = tmp / f"dask-{chunk}.jsonl"
                out.unlink(missing_ok=True)
                aero_cluster.sweep(plan, out, client=client, chunk=chunk, progress=False)

            t = timed(dask, args.repeats)
            same = (tmp / f"dask-{chunk}.jsonl").read_bytes() == reference
            rows.append((chunk, t, t[0] / rayon_t[0] - 1, same))
            print(f"dask chunk={chunk}: {fmt(t)}  vs rayon {100 * (t[0] / rayon_t[0] - 1):+.1f} %  "
                  f"file identical: {same}")
        default = aero_cluster.default_chunk(32, 2)
        print(f"default chunk for 32 cases on 2 workers: {default}")

        # Per-task overhead: empty chunks through the same submit/as_completed path.
        spec = (plan.case, plan.overrides, plan.grid, plan.stage)
        n = 400

        def empty_tasks():
            fs = [client.submit(aero_cluster.run_chunk, aeroctl.__version__, spec, [], pure=False)
                  for _ in range(n)]
            for f in distributed.as_completed(fs):
                f.result()

        over_t = timed(empty_tasks, args.repeats)
        per_task = over_t[0] / n
        print(f"{n} empty tasks: {fmt(over_t)} -> {1e3 * per_task:.2f} ms per task "
              f"({n / over_t[0]:.0f} tasks/s)")
    print(f"load after: {os.getloadavg()}")

    print("\n| executor | chunk | wall (median of %d, min-max) | vs rayon | same file |" % args.repeats)
    print("|---|---|---|---|---|")
    print(f"| `aeroctl sweep --jobs 2` | - | {fmt(rayon_t)} | - | - |")
    for chunk, t, rel, same in rows:
        print(f"| Dask, 2 workers | {chunk} | {fmt(t)} | {100 * rel:+.1f} % | {same} |")
    print(f"\nper case {fmt(case)}; per task overhead {1e3 * per_task:.2f} ms; "
          f"cluster start+stop {fmt(startup)}")


if __name__ == "__main__":
    main()
