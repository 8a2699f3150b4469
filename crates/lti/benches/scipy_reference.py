#!/usr/bin/env python3
"""scipy timing of the same DARE problems as benches/riccati_hinf.rs (for BENCHMARKS.md).

Run: python3 crates/lti/benches/scipy_reference.py
"""
import timeit

import numpy as np
import scipy.linalg as sla


def modal_plant(n):
    a = np.zeros((n, n))
    modes = n // 2
    for k in range(modes):
        w = 5.0 * 100.0 ** (k / (max(modes, 2) - 1))
        i = 2 * k
        a[i, i + 1] = 1.0
        a[i + 1, i] = -w * w
        a[i + 1, i + 1] = -2.0 * 0.01 * w
    if n % 2 == 1:
        a[n - 1, n - 1] = -20.0
    b = np.array([[1.0 + 0.1 * i if (i + j) % 2 == 1 else 0.3 for j in range(2)] for i in range(n)])
    c = np.array([[1.0 if (i + j) % 2 == 0 else 0.05 * j for j in range(n)] for i in range(2)])
    e = sla.expm(np.block([[a, b], [np.zeros((2, n + 2))]]) * 1e-3)
    return e[:n, :n], e[:n, n:], c


for n in (8, 17, 40):
    a, b, c = modal_plant(n)
    q = c.T @ c + 1e-3 * np.eye(n)
    r = np.eye(2)
    reps = 50 if n < 40 else 10
    t = timeit.timeit(lambda: sla.solve_discrete_are(a, b, q, r), number=reps) / reps
    print(f"scipy solve_discrete_are n={n}: {t * 1e3:.3f} ms")
