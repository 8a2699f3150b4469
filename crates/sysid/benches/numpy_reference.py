"""numpy reference for benches/sweep.rs: ARX order sweep n = 1..20 on T = 10^4 samples.

Same data generation as the criterion bench (the two-mode 4th-order system of
tests/identification.rs, Gaussian input sigma = 1, white output noise sigma = 0.01; numpy's
own seeded generator, so the samples differ but the problem is the same), and the paper's
regression for each order: Phi of N = T - n rows, theta = lstsq(Phi, Y), J = RMS residual.
A fresh build + lstsq per order, as a straightforward numpy user would write it.

Run: python3 crates/sysid/benches/numpy_reference.py
"""
import time

import numpy as np

T, N_MAX, REPEATS = 10_000, 20, 7


def two_mode_system():
    def pair(r, th):
        return np.array([1.0, -2.0 * r * np.cos(th), r * r])

    den = np.polymul(pair(0.98, 0.2), pair(0.95, 0.9))  # q^4 + c3 q^3 + ... + c0
    a = -den[1:][::-1]  # paper's a_0..a_3: q^4 - a_3 q^3 - ... - a_0
    b = np.array([0.3, -0.2, 0.5, 1.0])  # b_0..b_3
    return a, b


def record(rng):
    a, b = two_mode_system()
    n = len(a)
    u = rng.standard_normal(T)
    y = np.zeros(T)
    for k in range(T - n):
        y[k + n] = a @ y[k:k + n] + b @ u[k:k + n]
    return u, y + 0.01 * rng.standard_normal(T)


def sweep(u, y):
    out = []
    for n in range(1, N_MAX + 1):
        rows = T - n
        # phi_k = [y_{k+n-1} .. y_k, u_{k+n-1} .. u_k]  (paper eq. IOModel)
        phi = np.empty((rows, 2 * n))
        for i in range(n):
            phi[:, i] = y[n - 1 - i:n - 1 - i + rows]
            phi[:, n + i] = u[n - 1 - i:n - 1 - i + rows]
        target = y[n:]
        theta, *_ = np.linalg.lstsq(phi, target, rcond=None)
        out.append(np.sqrt(np.mean((target - phi @ theta) ** 2)))
    return out


def main():
    rng = np.random.default_rng(2024)
    u, y = record(rng)
    sweep(u, y)  # warm-up
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        j = sweep(u, y)
        times.append(time.perf_counter() - t0)
    print(f"numpy {np.__version__}: sweep n = 1..{N_MAX} on T = {T}: "
          f"median {1e3 * np.median(times):.1f} ms, min {1e3 * min(times):.1f} ms "
          f"over {REPEATS} runs")
    print("J(n) =", " ".join(f"{v:.3e}" for v in j))


if __name__ == "__main__":
    main()
