#!/usr/bin/env python3
"""50-digit H-infinity norms of ill-conditioned continuous closed loops (read by
crates/lti/tests/hinf_norm_golden.rs).

Run from the repository root:  python3 crates/lti/tests/data/gen_hinf_norm_golden.py
Reads and rewrites crates/lti/tests/data/hinf_norm_golden.json: each case's realization
(a, b, c, d: the COMPleib closed loops named in `provenance`, exact double values) is kept;
`hinf_norm` and `peak_frequency` are recomputed. Needs mpmath (generation only).

Why 50 digits: on these realizations every double-precision evaluator scatters (COMPleib NN17
at order 3: lti's level set 2.635721, a dense grid 2.6392 to 2.6477, SLICOT AB13DD 2.7449),
because the controller's gains of 1e12 cancel inside the loop. The exact norm of the given
double-precision matrices is computed here with 50 significant digits, so rounding in the
reference is ~1e-37 even after the 1e13 cancellation.

Method, independent of the Rust level-set algorithm: sigma_max(G(jw)) = sqrt(lambda_max(G^H G))
with G(jw) = C (jwI - A)^{-1} B + D in mpmath at 50 digits, on w = 0 and a log grid of
40 points per decade over [1e-4, 1e7], then golden-section search (relative width 1e-12)
on the bracket around each of the 4 best grid points. The peaks of these loops are broad
(half-widths > 0.1 decade), so the grid brackets the global maximum.
"""
import json
import os

import mpmath as mp

mp.mp.dps = 50
PATH = os.path.join(os.path.dirname(__file__), "hinf_norm_golden.json")


def sigma(a, b, c, d, w):
    n = a.rows
    g = c * (mp.inverse(mp.eye(n) * mp.mpc(0, w) - a) * b) + d
    h = g.transpose_conj() * g
    return mp.sqrt(max(mp.re(e) for e in mp.eig(h, left=False, right=False)))


def golden(f, a, b, tol):
    r = (mp.sqrt(5) - 1) / 2
    c, d = b - r * (b - a), a + r * (b - a)
    fc, fd = f(c), f(d)
    while b - a > tol * max(abs(b), mp.mpf("1e-30")):
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - r * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + r * (b - a)
            fd = f(d)
    return max((fc, c), (fd, d))


def hinf(a, b, c, d, lo=-4, hi=7, per_decade=40, top=4):
    k = (hi - lo) * per_decade
    ws = [mp.mpf(0)] + [mp.mpf(10) ** (lo + (hi - lo) * mp.mpf(i) / k) for i in range(k + 1)]
    vals = [sigma(a, b, c, d, w) for w in ws]
    order = sorted(range(len(ws)), key=lambda i: -vals[i])
    best = (vals[order[0]], ws[order[0]])
    for i in order[:top]:
        lo_w, hi_w = ws[max(i - 1, 0)], ws[min(i + 1, len(ws) - 1)]
        best = max(best, golden(lambda w: sigma(a, b, c, d, w), lo_w, hi_w, mp.mpf("1e-12")))
    return best


def main():
    data = json.load(open(PATH))
    for case in data["cases"]:
        a, b, c, d = (mp.matrix(case[k]) for k in "abcd")
        s, w = hinf(a, b, c, d)
        case["hinf_norm"] = float(s)
        case["peak_frequency"] = float(w)
        print(case["name"], mp.nstr(s, 17), mp.nstr(w, 10), flush=True)
    json.dump(data, open(PATH, "w"), indent=1)


if __name__ == "__main__":
    main()
