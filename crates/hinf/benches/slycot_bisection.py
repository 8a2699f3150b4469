"""Reference timing for BENCHMARKS.md: a gamma bisection to relative 1e-6 with slycot's
SB10DD on the same 17-state plant as benches/gamma_search.rs (7 lightly damped modes,
zeta = 0.02, dt = 0.005, the paper's W_y, W_u, weighted interconnection, exact shift).

Usage: python benches/slycot_bisection.py   (needs numpy, scipy, slycot)
The SB10DD success flag alone decides each step (no closed-loop verification), as a
typical Python user would do; 'about 0.17 s (5.7 ms per call)' is the issue's figure.
"""
import time
import numpy as np
import slycot


def modal_plant(modes, dt):
    n = 2 * modes
    a = np.zeros((n, n)); b = np.zeros((n, 1)); c = np.zeros((1, n))
    for k in range(modes):
        w = 2 * np.pi * (3.0 + 16.0 * k ** 1.3)
        z = 0.02
        r = np.exp(-z * w * dt); th = w * np.sqrt(1 - z * z) * dt
        i = 2 * k
        a[i:i + 2, i:i + 2] = r * np.array([[np.cos(th), np.sin(th)], [-np.sin(th), np.cos(th)]])
        b[i + 1, 0] = dt / (1.0 + k)
        c[0, i] = 1.0
    return a, b, c


def tf2ss(num, den):
    den = np.asarray(den, float) / den[0]
    n = len(den) - 1
    num = np.concatenate([np.zeros(n + 1 - len(num)), num]) / 1.0
    d0 = num[0]
    A = np.zeros((n, n)); A[0, :] = -den[1:]; A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1)); B[0, 0] = 1
    C = (num[1:] - d0 * den[1:]).reshape(1, n)
    return A, B, C, np.array([[d0]])


def weighted(g, wy, wu):
    (Ag, Bg, Cg), (Ay, By, Cy, Dy), (Au, Bu, Cu, Du) = g, wy, wu
    ng, ny, nu = len(Ag), len(Ay), len(Au)
    A = np.block([[Ag, np.zeros((ng, ny)), np.zeros((ng, nu))],
                  [By @ Cg, Ay, np.zeros((ny, nu))],
                  [np.zeros((nu, ng)), np.zeros((nu, ny)), Au]])
    B = np.block([[Bg, Bg], [np.zeros((ny, 1)), np.zeros((ny, 1))], [np.zeros((nu, 1)), Bu]])
    C = np.block([[Dy @ Cg, Cy, np.zeros((1, nu))], [np.zeros((1, ng + ny)), Cu], [Cg, np.zeros((1, ny + nu))]])
    D = np.array([[0.0, 0.0], [0.0, Du[0, 0]], [0.0, 0.0]])
    return A, B, C, D


def shift(A, B, C, D):
    # rows of z with zero D rows, then w columns with zero D columns (one sample each)
    C, D, B = C.copy(), D.copy(), B.copy()
    for i in range(2):
        if not D[i].any():
            C[i], D[i] = C[i] @ A, C[i] @ B
    for _ in range(len(A)):
        if abs(D[2, 0]) > 1e-12:
            break
        B[:, 0], D[:, 0] = A @ B[:, 0], C @ B[:, 0]
    return A, B, C, D


dt = 0.005
A, B, C, D = shift(*weighted(modal_plant(7, dt), tf2ss([7.75, -7.75], [1, -0.99, 0.98]), tf2ss([1.0], [1, 0.01])))
lo, hi, calls = 0.0, 1.0, 0
t0 = time.perf_counter()
while hi - lo > 1e-6 * hi:
    mid = 0.5 * (lo + hi)
    calls += 1
    try:
        slycot.sb10dd(len(A), 2, 3, 1, 1, mid, A, B, C, D)
        hi = mid
    except Exception:
        lo = mid
t = time.perf_counter() - t0
print(f"gamma {hi:.9f} calls {calls} total {t:.4f} s ({1e3 * t / calls:.2f} ms per call)")
