"""``python -m aeroctl sweep``: ``aeroctl sweep`` on a Dask cluster.

Takes the flags of ``aeroctl sweep`` (``--case``, ``--set``, ``--grid``, ``--stage``, ``--out``,
``--max-cases``, ``--yes``) plus where to run: ``--scheduler tcp://HOST:PORT`` (a running
``dask scheduler``) or ``--local-workers N`` (a ``LocalCluster`` on this machine, the default
with all cores). Writes the same JSON-lines file, resumable the same way. Errors are one line on
stderr and exit status 1.
"""

from __future__ import annotations

import argparse
import sys
from typing import List, Optional


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m aeroctl", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser(
        "sweep",
        help="aeroctl sweep on a Dask cluster",
        description="Sweep any scenario keys over a grid on a Dask cluster; one JSON line per "
        "case appended to --out in case order (the file of `aeroctl sweep`).",
    )
    s.add_argument("--case", default="harmonic", help="base scenario: harmonic, flutter or FILE.toml")
    s.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override applied to every case (repeatable)")
    s.add_argument("--grid", action="append", required=True, metavar="KEY=VALUES",
                   help="an axis: key=v1,v2,... or key=a..b (integers); repeat for a product grid")
    s.add_argument("--stage", default="pipeline", choices=["simulate", "identify", "pipeline"],
                   help="what each case computes")
    s.add_argument("--max-cases", type=int, default=1000, help="grids larger than this need --yes")
    s.add_argument("--yes", action="store_true")
    s.add_argument("--out", default="results/sweep.jsonl")
    where = s.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="address of a running dask scheduler")
    where.add_argument("--local-workers", type=int, metavar="N",
                       help="start a LocalCluster of N worker processes (default: all cores)")
    s.add_argument("--chunk", type=int, help="cases per Dask task (default: about 4 tasks per worker)")
    s.add_argument("--retries", type=int, default=2, help="Dask retries of a task that raises")
    s.add_argument("--timeout", type=float, default=10.0, help="seconds to reach the scheduler")
    s.add_argument("--parquet", metavar="FILE", help="also write the rows as Parquet")
    bar = s.add_mutually_exclusive_group()
    bar.add_argument("--progress", dest="progress", action="store_true", default=None)
    bar.add_argument("--no-progress", dest="progress", action="store_false")
    return p


def main(argv: Optional[List[str]] = None) -> int:
    args = _parser().parse_args(argv)
    from . import _core, cluster

    try:
        plan = _core.SweepPlan(args.case, args.overrides, args.grid, args.stage, args.max_cases, args.yes)
        r = cluster.sweep(
            plan,
            args.out,
            scheduler=args.scheduler,
            local_workers=args.local_workers,
            chunk=args.chunk,
            retries=args.retries,
            timeout=args.timeout,
            parquet=args.parquet,
            progress=args.progress,
        )
    except KeyboardInterrupt:
        print("error: interrupted (rows written so far are kept; rerun to resume)", file=sys.stderr)
        return 130
    except Exception as e:  # one line, as the aeroctl CLI prints its errors
        message = " ".join(str(e).split()) or type(e).__name__
        print(f"error: {message}", file=sys.stderr)
        return 1
    if r["repair"]:
        print(f"note: {r['repair']}", file=sys.stderr)
    print(f"{r['ran']} cases run, {r['skipped']} already in {args.out} (skipped)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
