"""Independent references and the side-by-side timing for the random-plant suite of issue 12.

For each of the 80 seeded plants of tests/common/random_plants.rs (exported by the Rust
example) this runs slycot's SB10DD in a *verified* bisection: a gamma is accepted only if
SB10DD succeeds AND the controller stabilizes the plant as given (numpy eigvals of the
closed loop) AND SLICOT's AB13DD closed-loop norm on the plant as given is <= gamma (1 + 1e-6)
-- the same acceptance rule as hinf's, with SLICOT's routines. SB10DD needs D12 of full
column rank and D21 of full row rank, so singular plants are given the epsilon-regularized
plant (z <- [z; eps s12 u] when D12 is deficient, y <- y + eps s21 v when D21 is; s the gain
scales max(|D12|, |C1||B2|), max(|D21|, |C2||B1|) in Frobenius norms), eps = 1e-2 ... 1e-6,
the norm always checked on the plant as given.

Second route, on every plant: the bilinear map s = (2/dt)(z - 1)/(z + 1) to continuous time
(norm-preserving; the image of a strictly proper singular plant has full-rank D12, D21
generically), SB10AD (job 4, the suboptimal controller at gamma) in the same verified
bisection, each controller mapped back and checked on the discrete plant as given.

Reference of a plant = the lowest closed-loop norm over these searches of the controller
each returns (the one of its smallest accepted gamma), the norm taken as the larger of
AB13DD's and a refined frequency grid's (AB13DD was found 0.7 % low on plant 79): an upper
bound of gamma_opt obtained without hinf. Written to
tests/data/random_suite_reference.json (the golden file of tests/random_suite.rs).

Timing (per plant, and per route of hinf's result and per class at the end): the verified bisection to relative 1e-6 from [0, hi] (hi grown x10 from 1), best of
3, on the plant as given (regular) or at eps = 1e-6 (singular: one search, the cheapest a
slycot user needs for one controller); where that search finds no verified controller at
all (SB10DD fails at every gamma, e.g. on n = 2 flexible plants at eps = 1e-6), the search
that found the reference instead (SB10DD at the reference's eps, or bilinear SB10AD,
whose calls are not counted) -- timing a failed search would compare hinf with nothing; beside hinf's time from `--ours FILE` (the example's
`--json` output of the same run); single-threaded BLAS (OPENBLAS_NUM_THREADS=1).

Usage (numpy, slycot 0.7.1):
  cargo run --release -p hinf --example random_suite -- --export /tmp/suite.json
  cargo run --release -p hinf --all-features --example random_suite -- --json /tmp/ours.json
  OPENBLAS_NUM_THREADS=1 python crates/hinf/benches/random_suite_slycot.py /tmp/suite.json \
      [--ours /tmp/ours.json] [--write-reference] [--no-timing]
"""
import json
import pathlib
import statistics
import sys
import time

import numpy as np
import slycot

here = pathlib.Path(__file__).resolve().parent
REF = here.parent / "tests" / "data" / "random_suite_reference.json"
TOL = 1e-6


def lft(P, nmeas, ncon, K):
    """Closed loop F_l(P, K) (A, B, C, D) with u = K y, D22 allowed."""
    A, B, C, D = P
    Ak, Bk, Ck, Dk = K
    m1, p1 = B.shape[1] - ncon, C.shape[0] - nmeas
    B1, B2 = B[:, :m1], B[:, m1:]
    C1, C2 = C[:p1], C[p1:]
    D11, D12, D21, D22 = D[:p1, :m1], D[:p1, m1:], D[p1:, :m1], D[p1:, m1:]
    # u = Ck xk + Dk y, y = C2 x + D21 w + D22 u  =>  u = M (Ck xk + Dk C2 x + Dk D21 w)
    M = np.linalg.inv(np.eye(ncon) - Dk @ D22)
    Acl = np.block([
        [A + B2 @ M @ Dk @ C2, B2 @ M @ Ck],
        [Bk @ (C2 + D22 @ M @ Dk @ C2), Ak + Bk @ D22 @ M @ Ck],
    ])
    Bcl = np.vstack([B1 + B2 @ M @ Dk @ D21, Bk @ (D21 + D22 @ M @ Dk @ D21)])
    Ccl = np.hstack([C1 + D12 @ M @ Dk @ C2, D12 @ M @ Ck])
    Dcl = D11 + D12 @ M @ Dk @ D21
    return Acl, Bcl, Ccl, Dcl


def verified_norm(P, nmeas, ncon, K, gamma):
    """AB13DD norm of the stable closed loop on P, or None (unstable / norm > gamma(1+tol))."""
    Acl, Bcl, Ccl, Dcl = lft(P, nmeas, ncon, K)
    if not np.all(np.isfinite(Acl)) or max(abs(np.linalg.eigvals(Acl))) >= 1.0:
        return None
    nc = Acl.shape[0]
    g, _ = slycot.ab13dd("D", "I", "S", "D", nc, Bcl.shape[1], Ccl.shape[0],
                         Acl, np.eye(nc), Bcl, Ccl, Dcl)
    return g if g <= gamma * (1 + TOL) else None


def grid_norm(P, nmeas, ncon, K):
    """sigma_max of the closed loop on 1001 angles of [0, pi] plus a fine grid (+-1e-3, 201
    points) around the angle of each closed-loop pole of modulus > 0.9: a lower estimate of
    the norm, to catch AB13DD values below the true peak (seen on plant 79: AB13DD 1.35869,
    grid 1.36804)."""
    Acl, Bcl, Ccl, Dcl = lft(P, nmeas, ncon, K)
    I = np.eye(Acl.shape[0])
    th = [np.linspace(0, np.pi, 1001)]
    for l in np.linalg.eigvals(Acl):
        if abs(l) > 0.9:
            a = abs(np.angle(l))
            th.append(np.clip(np.linspace(a - 1e-3, a + 1e-3, 201), 0, np.pi))
    th = np.concatenate(th)
    z = np.exp(1j * th)
    return max(np.linalg.svd(Ccl @ np.linalg.solve(zi * I - Acl, Bcl) + Dcl, compute_uv=False)[0]
               for zi in z)


def regularize(P, nmeas, ncon, e12, e21):
    A, B, C, D = P
    n = A.shape[0]
    m1, p1 = B.shape[1] - ncon, C.shape[0] - nmeas
    B1, B2 = B[:, :m1], B[:, m1:]
    C1, C2 = C[:p1], C[p1:]
    D11, D12, D21, D22 = D[:p1, :m1], D[:p1, m1:], D[p1:, :m1], D[p1:, m1:]
    rz = ncon if e12 else 0
    cw = nmeas if e21 else 0
    B1 = np.hstack([B1, np.zeros((n, cw))])
    C1 = np.vstack([C1, np.zeros((rz, n))])
    D11 = np.block([[D11, np.zeros((p1, cw))], [np.zeros((rz, m1)), np.zeros((rz, cw))]])
    D12 = np.vstack([D12, e12 * np.eye(ncon)]) if e12 else D12
    D21 = np.hstack([D21, e21 * np.eye(nmeas)]) if e21 else D21
    return (A, np.hstack([B1, B2]), np.vstack([C1, C2]),
            np.block([[D11, D12], [D21, D22]]))


def bisect(step):
    """The verified bisection shared by both routes: `step(g)` is the verified norm of the
    controller at gamma g, or None. hi grows x10 from 1 until a step is accepted (16 times
    at most), then [lo, hi] is halved (geometrically while hi/lo > 4) to relative TOL; returns
    the smallest accepted gamma, or None when no gamma up to 1e15 is accepted."""
    lo, hi = 0.0, 1.0
    for _ in range(16):
        if step(hi) is not None:
            break
        lo, hi = hi, 10 * hi
    else:
        return None
    while hi - lo > TOL * hi:
        mid = 0.5 * (lo + hi) if lo == 0 or hi / lo <= 4 else np.sqrt(lo * hi)
        if step(mid) is None:
            lo = mid
        else:
            hi = mid
    return hi


def search(Ps, P, nmeas, ncon):
    """Verified SB10DD bisection on Ps, norms checked on P: (gamma, best norm, calls)."""
    A, B, C, D = Ps
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    calls = 0

    last = {}

    def step(g):
        nonlocal calls
        calls += 1
        try:
            r = slycot.sb10dd(n, m, p, ncon, nmeas, g, A, B, C, D)
        except Exception:
            return None
        v = verified_norm(P, nmeas, ncon, r[1:5], g)
        if v is not None:
            last["K"], last["norm"] = r[1:5], v
        return v

    hi = bisect(step)
    # the norm of the controller returned (that of the smallest accepted gamma)
    return hi, last.get("norm"), calls, last.get("K")


def bilinear(P, alpha):
    """Discrete -> continuous, s = alpha (z - 1)/(z + 1): every H-infinity norm preserved."""
    A, B, C, D = P
    I = np.eye(A.shape[0])
    M = np.linalg.inv(A + I)
    r = np.sqrt(2 * alpha)
    return alpha * (A - I) @ M, r * M @ B, r * C @ M, D - C @ M @ B


def bilinear_back(K, alpha):
    """Continuous -> discrete, the inverse of `bilinear`."""
    Ac, Bc, Cc, Dc = K
    I = np.eye(Ac.shape[0])
    N = np.linalg.inv(alpha * I - Ac)
    r = np.sqrt(2 * alpha)
    return (alpha * I + Ac) @ N, r * N @ Bc, r * Cc @ N, Dc + Cc @ N @ Bc


def search_bilinear(P, nmeas, ncon, dt):
    """Verified bisection with SB10AD (job 4: the suboptimal controller at gamma) on the
    bilinear image of P (which has D12, D21 of full rank generically even when P is
    singular), the controller mapped back and checked on P: (gamma, best norm, calls)."""
    alpha = 2.0 / dt
    Pc = bilinear(P, alpha)
    A, B, C, D = Pc
    n, m, p = A.shape[0], B.shape[1], C.shape[0]

    last = {}

    def step(g):
        try:
            r = slycot.sb10ad(n, m, p, ncon, nmeas, g, A, B, C, D, job=4)
            K = bilinear_back(r[1:5], alpha)
        except Exception:
            return None
        v = verified_norm(P, nmeas, ncon, K, g)
        if v is not None:
            last["K"], last["norm"] = K, v
        return v

    hi = bisect(step)
    return hi, last.get("norm"), 0, last.get("K")


def main():
    args = sys.argv[1:]
    suite = json.loads(pathlib.Path(args[0]).read_text())
    ours = {}
    if "--ours" in args:
        ours = {r["index"]: r for r in json.loads(pathlib.Path(args[args.index("--ours") + 1]).read_text())}
    timing = "--no-timing" not in args
    refs, ratios, calls_all = [], [], []
    # (hinf Riccati steps, time ratio) per route of hinf's result and per plant class
    groups = {}
    for pl in suite["plants"]:
        P = tuple(np.array(pl[k], dtype=float) for k in "abcd")
        nmeas, ncon = pl["nmeas"], pl["ncon"]
        A, B, C, D = P
        m1, p1 = B.shape[1] - ncon, C.shape[0] - nmeas
        D12, D21 = D[:p1, m1:], D[p1:, :m1]
        sing12 = np.linalg.matrix_rank(D12, 1e-10 * max(np.abs(D12).max(), 1e-300)) < ncon if D12.any() else True
        sing21 = np.linalg.matrix_rank(D21, 1e-10 * max(np.abs(D21).max(), 1e-300)) < nmeas if D21.any() else True
        best, how, timed_P = None, None, P
        if not (sing12 or sing21):
            g, norm, calls, K = search(P, P, nmeas, ncon)
            if K is not None:
                best, how = max(norm, grid_norm(P, nmeas, ncon, K)), "sb10dd"
        else:
            s12 = max(np.linalg.norm(D12), np.linalg.norm(C[:p1]) * np.linalg.norm(B[:, m1:]))
            s21 = max(np.linalg.norm(D21), np.linalg.norm(C[p1:]) * np.linalg.norm(B[:, :m1]))
            for k in range(2, 7):
                eps = 10.0 ** -k
                Ps = regularize(P, nmeas, ncon, eps * s12 if sing12 else 0, eps * s21 if sing21 else 0)
                g, norm, calls, K = search(Ps, P, nmeas, ncon)
                if K is not None:
                    norm = max(norm, grid_norm(P, nmeas, ncon, K))
                if norm is not None and (best is None or norm < best):
                    best, how = norm, f"sb10dd eps={eps:.0e}"
                if k == 6:
                    timed_P = Ps
        g, norm, _, K = search_bilinear(P, nmeas, ncon, pl["dt"])
        if K is not None:
            norm = max(norm, grid_norm(P, nmeas, ncon, K))
        if norm is not None and (best is None or norm < best):
            best, how = norm, "bilinear sb10ad"
        line = f"{pl['label']}: reference {best} ({how}; bilinear sb10ad {norm})"
        if timing:
            # the search timed must return a verified controller: SB10DD on `timed_P`
            # (the plant, or eps = 1e-6) when it does, else the search that found the
            # reference (SB10DD at the eps of the reference, or bilinear SB10AD)
            timed = lambda: search(timed_P, P, nmeas, ncon)
            what = "SB10DD" if timed_P is P else "SB10DD eps=1e-6"
            if timed()[3] is None and how is not None:
                if how.startswith("sb10dd eps="):
                    eps = float(how.split("=")[1])
                    Pr = regularize(P, nmeas, ncon, eps * s12 if sing12 else 0,
                                    eps * s21 if sing21 else 0)
                    timed = lambda: search(Pr, P, nmeas, ncon)
                    what = f"SB10DD eps={eps:.0e} (eps=1e-6 found no controller)"
                elif how == "bilinear sb10ad":
                    timed = lambda: search_bilinear(P, nmeas, ncon, pl["dt"])
                    what = "bilinear SB10AD (SB10DD found no controller)"
            runs = []
            for _ in range(3):
                t0 = time.perf_counter()
                g, norm, calls, _ = timed()
                runs.append(time.perf_counter() - t0)
            t = min(runs)
            calls_all.append(calls)
            line += f"; verified {what} bisection {1e3 * t:.2f} ms ({calls} calls)"
            if pl["index"] in ours:
                r = ours[pl["index"]]
                ratios.append(r["seconds"] / t)
                route = r["route"].split("=")[0]
                for key in (f"route {route}", f"class {pl['class']}", "all"):
                    groups.setdefault(key, []).append((r["iterations"], ratios[-1]))
                line += f"; hinf {1e3 * r['seconds']:.2f} ms ({r['iterations']} steps), ratio {ratios[-1]:.3f}"
                if best is not None:
                    line += f", hinf gamma - reference {(r['gamma'] - best) / best:+.2e}"
        print(line, flush=True)
        if best is not None:
            refs.append({"index": pl["index"], "fingerprint": pl["fingerprint"],
                         "gamma": best, "method": how})
    print(f"\n{len(refs)} of {len(suite['plants'])} plants have a verified slycot reference")
    if calls_all:
        print(f"SB10DD calls per verified bisection: median {statistics.median(calls_all)}, max {max(calls_all)}")
    if ratios:
        print(f"hinf time / verified SB10DD bisection: median {statistics.median(ratios):.3f}, "
              f"worst {max(ratios):.3f}, best {min(ratios):.3f} ({len(ratios)} plants)")
    if groups:
        print("group | plants | hinf steps median / max | hinf / verified SB10DD median / worst")
        for key in sorted(groups):
            st = [g[0] for g in groups[key]]
            ra = [g[1] for g in groups[key]]
            print(f"{key} | {len(st)} | {statistics.median(st):g} / {max(st)} | "
                  f"{statistics.median(ra):.3f} / {max(ra):.3f}")
    if "--write-reference" in args:
        REF.write_text(json.dumps({
            "generated_by": "crates/hinf/benches/random_suite_slycot.py (slycot "
                            + slycot.__version__ + ")",
            "seed": suite["seed"],
            "references": refs,
        }, indent=1) + "\n")
        print(f"wrote {REF}")


if __name__ == "__main__":
    main()
