#!/usr/bin/env python3
"""Issue 26 items 4-5 on flow conditions and sensors no test uses: a seeded suite of
(mu, M_inf, x*) cases, each a gain schedule over lambda in [0, 750] (`aeroctl schedule`, step 5)
and the ramp 0 -> 750 over 2 s on the nonlinear FEM with the schedule in the loop.

Per case: controllers, the largest closed-loop spectral radius and ||S||inf / max(1, bound) over
the 151 grid points (full linearized FEM), the open-loop limit cycle at lambda = 750 (4 s at
constant lambda), and the scheduled ramp's peak tip over it over the whole record ("at every
time"), before lambda = 140 and after, and its growth over the seed's free response (the largest
|tip| over the first 50 ms). The ramp's seed is `reproduce::envelope::RAMP_IMPULSE` (1e-6 N s at
t = 0; the reason is documented there).

    python3 scripts/schedule-suite.py [AEROCTL] [CASES] [SEED]
"""
import csv, json, random, statistics, subprocess, sys, tempfile, os

aeroctl = sys.argv[1] if len(sys.argv) > 1 else "target/release/aeroctl"
count = int(sys.argv[2]) if len(sys.argv) > 2 else 4
rng = random.Random(int(sys.argv[3]) if len(sys.argv) > 3 else 26)
SEED = 1e-6
weights = ["identification.method=linearized", "synthesis.interconnection=sensitivity",
           'synthesis.w_y={kind="gain",value=1.0}', 'synthesis.w_u={kind="gain",value=1e-4}']


def run(args, sets):
    cmd = [aeroctl] + args + ["--case", "flutter"]
    for s in weights + sets:
        cmd += ["--set", s]
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


rows = []
for i in range(count):
    mu, mach, xs = rng.uniform(0.05, 0.2), rng.uniform(4.0, 10.0), rng.uniform(0.6, 1.0)
    case = [f"aero.mu={mu:.4f}", f"aero.mach={mach:.4f}", f"sensor.location={xs:.4f}"]
    with tempfile.TemporaryDirectory() as d:
        check = json.loads(run(["schedule", "--json", "--out", d], case))
        sched = os.path.join(d, "schedule.json")
        lco = json.loads(run(["simulate", "--json"], case + ["aero.lambda=750",
                                                           "simulation.samples=4000"]))
        lco = lco["steady_state"]["half_peak_to_peak"]
        run(["simulate", "--controller", sched, "--out", os.path.join(d, "ramp")],
            case + ["aero.lambda_schedule=[[0, 0], [2, 750]]", f"simulation.initial_impulse={SEED}"])
        r = list(csv.DictReader(open(os.path.join(d, "ramp", "simulate.csv"))))
        y = [abs(float(x["y"])) for x in r]
        cr = next(k for k, x in enumerate(r) if float(x["lambda"]) >= 140.0)
        seed_end = next(k for k, x in enumerate(r) if float(x["t"]) >= 0.05)
        rows.append(dict(mu=mu, mach=mach, sensor=xs, controllers=len(check["entries"]),
                         all_pass=check["all_pass"], radius=check["worst_radius"],
                         ratio=check["worst_ratio"], lco=lco, whole=max(y) / lco,
                         before=max(y[:cr]) / lco, after=max(y[cr:]) / lco,
                         growth=max(y) / max(y[:seed_end])))
        print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                       for k, v in rows[-1].items()), flush=True)

for key in ["radius", "ratio", "whole", "after", "growth"]:
    v = [r[key] for r in rows]
    print(f"{key}: median {statistics.median(v):.4g}, worst {max(v):.4g}")
print("all pass:", all(r["all_pass"] for r in rows))
