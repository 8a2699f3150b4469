#!/usr/bin/env python3
"""Golden reference data for crates/lti (read by crates/lti/tests/golden.rs).

Run from the repository root:  python3 crates/lti/tests/data/gen_lti.py
Writes crates/lti/tests/data/lti_golden.json. Needs numpy and scipy (generation only; the
Rust tests read the committed JSON).

References, all independent of the Rust implementation:
- DARE / CARE: scipy.linalg.solve_discrete_are / solve_continuous_are (LAPACK QZ), then
  Newton (Hewer / Kleinman) steps with scipy's Lyapunov solvers until the residual stops
  decreasing: scipy returns no refined solution, and on the 40-state CARE its relative
  residual is 1.4e-9, too coarse for a reference.
- ZOH: scipy.linalg.expm of the augmented matrix [[A, B], [0, 0]] dt.
- Tustin: scipy.signal.cont2discrete(method="bilinear"), compared through its frequency
  response (realizations differ; the transfer function does not).
- H2: scipy.linalg.solve_continuous_lyapunov / solve_discrete_lyapunov + trace.
- H-infinity: a *different* algorithm from the Rust level-set method: dense log-spaced
  frequency grid (plus the pole magnitudes) followed by bounded scalar maximization
  (scipy.optimize.minimize_scalar) around every local maximum of the grid.
"""
import json
import os

import numpy as np
import scipy
import scipy.linalg as sla
import scipy.optimize as sopt
import scipy.signal as ssig

SEED = 20261214
rng = np.random.default_rng(SEED)


def mat(x):
    return np.atleast_2d(np.asarray(x, dtype=float)).tolist()


def stable_continuous(n, margin):
    m = rng.standard_normal((n, n))
    shift = np.max(np.linalg.eigvals(m).real) + margin
    return m - shift * np.eye(n)


def stable_discrete(n, radius):
    m = rng.standard_normal((n, n))
    return m * (radius / np.max(np.abs(np.linalg.eigvals(m))))


def sigma_max(a, b, c, d, z):
    n = a.shape[0]
    g = c @ np.linalg.solve(z * np.eye(n) - a, b) + d
    return np.linalg.svd(g, compute_uv=False)[0]


def hinf_reference(a, b, c, d, dt):
    """sup over frequency of sigma_max, by grid + local bounded maximization."""
    if dt is None:
        poles = np.abs(np.linalg.eigvals(a))
        lo, hi = 1e-4 * max(poles.min(), 1e-3), 1e4 * poles.max()
        grid = np.concatenate([[0.0], np.logspace(np.log10(lo), np.log10(hi), 20000), poles])
        pt = lambda w: 1j * w
    else:
        nyq = np.pi / dt
        grid = np.concatenate([np.linspace(0.0, nyq, 20000), np.logspace(-6, 0, 2000) * nyq])
        pt = lambda w: np.exp(1j * w * dt)
    grid = np.unique(grid)
    vals = np.array([sigma_max(a, b, c, d, pt(w)) for w in grid])
    best_v, best_w = vals.max(), grid[vals.argmax()]
    if dt is None:
        dinf = np.linalg.svd(d, compute_uv=False)[0] if d.size else 0.0
        if dinf > best_v:
            best_v, best_w = dinf, float("inf")
    for k in range(1, len(grid) - 1):
        if vals[k] >= vals[k - 1] and vals[k] >= vals[k + 1]:
            res = sopt.minimize_scalar(
                lambda w: -sigma_max(a, b, c, d, pt(w)),
                bounds=(grid[k - 1], grid[k + 1]),
                method="bounded",
                options={"xatol": 1e-13 * max(grid[k], 1e-12), "maxiter": 500},
            )
            if -res.fun > best_v:
                best_v, best_w = -res.fun, res.x
    return float(best_v), float(best_w)


def dare_residual(a, b, q, r, s, x):
    k = np.linalg.solve(r + b.T @ x @ b, b.T @ x @ a + s.T)
    res = a.T @ x @ a - x - (a.T @ x @ b + s) @ k + q
    return res, a - b @ k


def care_residual(a, b, q, r, s, x):
    k = np.linalg.solve(r, b.T @ x + s.T)
    res = a.T @ x + x @ a - (x @ b + s) @ k + q
    return res, a - b @ k


def refine(x, residual, step, a, b, q, r, s):
    """Newton refinement of a Riccati solution; stops when the residual stops falling."""
    res, ac = residual(a, b, q, r, s, x)
    for _ in range(10):
        e = step(ac.T, -res if step is sla.solve_continuous_lyapunov else res)
        xn = 0.5 * ((x + e) + (x + e).T)
        resn, acn = residual(a, b, q, r, s, xn)
        if np.linalg.norm(resn) >= np.linalg.norm(res):
            break
        x, res, ac = xn, resn, acn
    return x


def riccati_cases():
    dare, care = [], []
    for (n, m) in [(2, 1), (4, 2), (6, 2), (8, 3), (12, 4), (40, 3)]:
        # Small cases: 0.6·randn (strongly unstable for larger n). n = 40: spectral radius
        # 1.05, like a real (mildly unstable) plant; 0.6·randn(40) has rho ~ 4 and gives
        # ||X|| ~ 1e13 with scipy's own residual at 4e-3, a useless reference.
        a = rng.standard_normal((n, n)) * 0.6 if n <= 12 else stable_discrete(n, 1.05)
        b = rng.standard_normal((n, m))
        cq = rng.standard_normal((n, n))
        q = cq.T @ cq / n + 0.1 * np.eye(n)
        cr = rng.standard_normal((m, m))
        r = cr.T @ cr + 0.5 * np.eye(m)
        s = 0.1 * rng.standard_normal((n, m))
        x = sla.solve_discrete_are(a, b, q, r, s=s)
        x = refine(x, dare_residual, sla.solve_discrete_lyapunov, a, b, q, r, s)
        dare.append(dict(name=f"random n={n} m={m} with S", a=mat(a), b=mat(b), q=mat(q), r=mat(r), s=mat(s), x=mat(x)))
        x = sla.solve_continuous_are(a, b, q, r, s=s)
        x = refine(x, care_residual, sla.solve_continuous_lyapunov, a, b, q, r, s)
        care.append(dict(name=f"random n={n} m={m} with S", a=mat(a), b=mat(b), q=mat(q), r=mat(r), s=mat(s), x=mat(x)))
    # ARX companion model with singular A (last coefficient zero), output weight only.
    coeffs = [1.2, -0.5, 0.1, 0.0]
    n = len(coeffs)
    a = np.zeros((n, n))
    a[0, :] = coeffs
    a[1:, :-1] = np.eye(n - 1)
    b = np.zeros((n, 1))
    b[0, 0] = 1.0
    c = np.array([[0.3, 0.2, -0.1, 0.05]])
    q = c.T @ c
    r = np.array([[0.01]])
    x = sla.solve_discrete_are(a, b, q, r)
    x = refine(x, dare_residual, sla.solve_discrete_lyapunov, a, b, q, r, np.zeros((n, 1)))
    dare.append(dict(name="ARX companion, singular A", a=mat(a), b=mat(b), q=mat(q), r=mat(r), s=None, x=mat(x)))
    # Indefinite R of the discrete H-infinity form diag(R1, -gamma^2 I), gamma large enough.
    n = 3
    a = stable_discrete(n, 0.9)
    b1 = rng.standard_normal((n, 1))
    b2 = rng.standard_normal((n, 1))
    b = np.hstack([b2, b1])
    q = np.eye(n)
    r = np.diag([1.0, -100.0])
    x = sla.solve_discrete_are(a, b, q, r)
    x = refine(x, dare_residual, sla.solve_discrete_lyapunov, a, b, q, r, np.zeros((n, 2)))
    dare.append(dict(name="indefinite R = diag(1, -gamma^2)", a=mat(a), b=mat(b), q=mat(q), r=mat(r), s=None, x=mat(x)))
    # Badly scaled realization of a lightly damped mode (the controllable canonical form of
    # w^2/(s^2 + 2 zeta w s + w^2), w = 50, zeta = 0.01): continuous for the CARE, ZOH at 1 ms
    # for the DARE; Q = C^T C (rank one), R = 1e-2.
    w, z = 50.0, 0.01
    a = np.array([[0.0, 1.0], [-w * w, -2 * z * w]])
    b = np.array([[0.0], [1.0]])
    c = np.array([[w * w, 0.0]])
    q = c.T @ c
    r = np.array([[1e-2]])
    s0 = np.zeros((2, 1))
    x = refine(sla.solve_continuous_are(a, b, q, r), care_residual, sla.solve_continuous_lyapunov, a, b, q, r, s0)
    care.append(dict(name="badly scaled lightly damped mode", a=mat(a), b=mat(b), q=mat(q), r=mat(r), s=mat(s0), x=mat(x)))
    e = sla.expm(np.block([[a, b], [np.zeros((1, 3))]]) * 1e-3)
    ad, bd = e[:2, :2], e[:2, 2:]
    x = refine(sla.solve_discrete_are(ad, bd, q, r), dare_residual, sla.solve_discrete_lyapunov, ad, bd, q, r, s0)
    dare.append(dict(name="badly scaled lightly damped mode, ZOH", a=mat(ad), b=mat(bd), q=mat(q), r=mat(r), s=None, x=mat(x)))
    return dare, care


def c2d_cases():
    out = []
    for (n, m, p, dt) in [(2, 1, 1, 0.1), (5, 2, 3, 0.05), (9, 3, 2, 0.02)]:
        a = stable_continuous(n, 0.5) * 3.0
        b = rng.standard_normal((n, m))
        c = rng.standard_normal((p, n))
        d = rng.standard_normal((p, m))
        e = sla.expm(np.block([[a, b], [np.zeros((m, n + m))]]) * dt)
        ad, bd = e[:n, :n], e[:n, n:]
        at, bt, ct, dtt, _ = ssig.cont2discrete((a, b, c, d), dt, method="bilinear")
        pts = [np.exp(1j * th) for th in (0.1, 0.7, 2.0, 3.0)]
        tus = [np.asarray(ct @ np.linalg.solve(z * np.eye(n) - at, bt) + dtt) for z in pts]
        out.append(dict(
            a=mat(a), b=mat(b), c=mat(c), d=mat(d), dt=dt, zoh_a=mat(ad), zoh_b=mat(bd),
            tustin_points=[[z.real, z.imag] for z in pts],
            tustin_re=[mat(g.real) for g in tus], tustin_im=[mat(g.imag) for g in tus],
        ))
    return out


def norm_cases():
    out = []
    for k, (n, m, p, dt) in enumerate([(3, 1, 1, None), (6, 2, 2, None), (10, 2, 3, None),
                                        (3, 1, 1, 0.1), (6, 2, 2, 0.01), (10, 3, 2, 1.0),
                                        (30, 2, 2, None), (40, 2, 2, 0.05)]):
        if dt is None:
            a = stable_continuous(n, 0.05 + 0.2 * k)
        else:
            a = stable_discrete(n, 0.7 + 0.04 * k)
        b = rng.standard_normal((n, m))
        c = rng.standard_normal((p, n))
        d = 0.3 * rng.standard_normal((p, m))
        if dt is None:
            w = sla.solve_continuous_lyapunov(a, -b @ b.T)
            h2 = float(np.sqrt(np.trace(c @ w @ c.T)))  # with D = 0
        else:
            w = sla.solve_discrete_lyapunov(a, b @ b.T)
            h2 = float(np.sqrt(np.trace(c @ w @ c.T + d @ d.T)))
        hinf, wpk = hinf_reference(a, b, c, d, dt)
        out.append(dict(a=mat(a), b=mat(b), c=mat(c), d=mat(d), dt=dt, h2_with_zero_d_if_continuous=h2,
                        hinf=hinf, hinf_peak=wpk))
    return out


def main():
    dare, care = riccati_cases()
    data = dict(
        generator="crates/lti/tests/data/gen_lti.py",
        seed=SEED,
        numpy=np.__version__,
        scipy=scipy.__version__,
        dare=dare,
        care=care,
        c2d=c2d_cases(),
        norms=norm_cases(),
    )
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "lti_golden.json")
    with open(path, "w") as f:
        json.dump(data, f, indent=1)
    print("wrote", path)


if __name__ == "__main__":
    main()
