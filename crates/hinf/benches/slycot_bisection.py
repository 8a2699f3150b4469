"""Reference timing for BENCHMARKS.md: a gamma bisection to relative 1e-6 with slycot's
SB10DD on exactly the 17-state plant of benches/gamma_search.rs.

The plant is read from benches/plant_17_states.json, written by the Rust bench
(`HINF_EXPORT_PLANT=$PWD/crates/hinf/benches/plant_17_states.json cargo bench -p hinf
--bench gamma_search`): 7 lightly damped modes (zeta = 0.02, dt = 0.005), the paper's
W_y, W_u, weighted interconnection. SB10DD needs D12 full column rank and D21 full row
rank, so it is given the 'shifted' plant: hinf's exact one-sample shift of the same
plant, which leaves the H-infinity norm of every closed loop unchanged.

Usage: python benches/slycot_bisection.py   (numpy, slycot 0.7.1)
Two timed loops, both bisecting from [0, 1] to relative 1e-6:
- "flag-only": the SB10DD success flag alone decides each step, as a typical Python user
  would do. It returns a wrong gamma on this plant (SB10DD reports success below gamma_opt);
  its final controller is checked outside the timing (closed-loop poles and the peak of
  sigma_max on a frequency grid refined by golden section).
- "verified": a step is accepted only if SB10DD succeeds AND its controller is stabilizing
  (numpy eigvals of the closed loop) AND the closed-loop H-infinity norm by SLICOT's
  AB13DD is <= gamma (1 + 1e-6): the same acceptance rule as hinf's, with SLICOT's own
  exact norm routine, i.e. the cheapest correct gamma search slycot offers.
"""
import json
import pathlib
import statistics
import time

import numpy as np
import slycot

here = pathlib.Path(__file__).resolve().parent
doc = json.loads((here / "plant_17_states.json").read_text())
sh = doc["shifted"]
A, B, C, D = (np.array(sh[k], dtype=float) for k in "abcd")
n, m, p = A.shape[0], B.shape[1], C.shape[0]
ncon, nmeas = doc["ncon"], doc["nmeas"]
assert n == 17


def bisection():
    lo, hi, calls, ctrl = 0.0, 1.0, 0, None
    while hi - lo > 1e-6 * hi:
        mid = 0.5 * (lo + hi)
        calls += 1
        try:
            r = slycot.sb10dd(n, m, p, ncon, nmeas, mid, A, B, C, D)
            hi, ctrl = mid, r
        except Exception:
            lo = mid
    return lo, hi, calls, ctrl


def timed(search, repeats=7):
    """(result of the last run, wall times of `repeats` runs)."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = search()
        times.append(time.perf_counter() - t0)
    return result, times


(lo, hi, calls, ctrl), runs = timed(bisection)
t = min(runs)
print(f"gamma {hi:.9f} (bracket {lo:.9f}, {hi:.9f}) calls {calls}")
print(f"time min {t:.4f} s, median {statistics.median(runs):.4f} s over {len(runs)} runs "
      f"({1e3 * t / calls:.2f} ms per call)")

m1, p1 = m - ncon, p - nmeas
B1, B2 = B[:, :m1], B[:, m1:]
C1, C2 = C[:p1], C[p1:]
D11, D12, D21, D22 = D[:p1, :m1], D[:p1, m1:], D[p1:, :m1], D[p1:, m1:]
assert not D22.any()  # so the closed loop below needs no loop transformation


def closed_loop(ctrl):
    """Closed loop (A, B, C, D) of the shifted plant with an SB10DD controller u = K y."""
    Ak, Bk, Ck, Dk = ctrl[1:5]
    Acl = np.block([[A + B2 @ Dk @ C2, B2 @ Ck], [Bk @ C2, Ak]])
    Bcl = np.vstack([B1 + B2 @ Dk @ D21, Bk @ D21])
    Ccl = np.hstack([C1 + D12 @ Dk @ C2, D12 @ Ck])
    Dcl = D11 + D12 @ Dk @ D21
    return Acl, Bcl, Ccl, Dcl


def closed_loop_check(ctrl):
    """Spectral radius and H-infinity norm (grid of 2001 points on [0, pi], then golden
    section around the largest grid value: a lower bound, accurate for one dominant peak)
    of the closed loop with an SB10DD controller u = K y."""
    Acl, Bcl, Ccl, Dcl = closed_loop(ctrl)
    rho = max(abs(np.linalg.eigvals(Acl)))
    eye = np.eye(Acl.shape[0])

    def sigma(th):
        g = Ccl @ np.linalg.solve(np.exp(1j * th) * eye - Acl, Bcl) + Dcl
        return np.linalg.svd(g, compute_uv=False)[0]

    grid = np.linspace(0.0, np.pi, 2001)
    vals = [sigma(th) for th in grid]
    k = int(np.argmax(vals))
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    r = 0.5 * (np.sqrt(5) - 1)
    for _ in range(60):
        x1, x2 = b - r * (b - a), a + r * (b - a)
        if sigma(x1) > sigma(x2):
            b = x2
        else:
            a = x1
    return rho, max(sigma(0.5 * (a + b)), max(vals))


def verified_bisection():
    lo, hi, calls, norm = 0.0, 1.0, 0, None
    while hi - lo > 1e-6 * hi:
        mid = 0.5 * (lo + hi)
        calls += 1
        ok = False
        try:
            r = slycot.sb10dd(n, m, p, ncon, nmeas, mid, A, B, C, D)
            Acl, Bcl, Ccl, Dcl = closed_loop(r)
            if max(abs(np.linalg.eigvals(Acl))) < 1.0:
                nc = Acl.shape[0]
                g, _ = slycot.ab13dd("D", "I", "S", "D", nc, Bcl.shape[1], Ccl.shape[0],
                                     Acl, np.eye(nc), Bcl, Ccl, Dcl)
                ok = g <= mid * (1 + 1e-6)
                if ok:
                    norm = g
        except Exception:
            pass
        lo, hi = (lo, mid) if ok else (mid, hi)
    return lo, hi, calls, norm


(vlo, vhi, vcalls, vnorm), vruns = timed(verified_bisection)
print(f"verified loop: gamma {vhi:.9f} (bracket {vlo:.9f}, {vhi:.9f}] calls {vcalls}, "
      f"AB13DD norm {vnorm:.9f}; time min {min(vruns):.4f} s, median "
      f"{statistics.median(vruns):.4f} s over {len(vruns)} runs")

rho, peak = closed_loop_check(ctrl)
print(f"final SB10DD controller: closed-loop spectral radius {rho:.9f}, "
      f"H-infinity norm {peak:.9f} at gamma {hi:.9f}"
      + ("  <-- exceeds gamma: SB10DD reported success below gamma_opt" if peak > hi * (1 + 1e-6) else ""))

# Cross-check of gamma_opt (not timed): the same bisection, a step accepted only if the
# SB10DD controller is stabilizing and its closed-loop norm is <= gamma.
lo, hi = 0.0, 1.0
while hi - lo > 1e-6 * hi:
    mid = 0.5 * (lo + hi)
    try:
        r = slycot.sb10dd(n, m, p, ncon, nmeas, mid, A, B, C, D)
        rho, peak = closed_loop_check(r)
        ok = rho < 1 and peak <= mid
    except Exception:
        ok = False
    lo, hi = (lo, mid) if ok else (mid, hi)
print(f"verified SB10DD bisection: gamma_opt in ({lo:.9f}, {hi:.9f}]")
