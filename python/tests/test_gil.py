"""`simulate` releases the GIL: two threads' calls run at the same time, and Python code in the
main thread keeps running meanwhile."""

import threading
import time

import aeroctl

SC = aeroctl.Scenario("harmonic").with_(simulation__samples=1500)


def test_two_simulations_overlap_in_wall_time():
    aeroctl.simulate(SC)  # warm up (page in the library)
    spans = []
    barrier = threading.Barrier(2)

    def run():
        barrier.wait()
        t0 = time.perf_counter()
        aeroctl.simulate(SC)
        spans.append((t0, time.perf_counter()))

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    (a0, a1), (b0, b1) = sorted(spans)
    overlap = min(a1, b1) - max(a0, b0)
    shorter = min(a1 - a0, b1 - b0)
    # Holding the GIL, the second call could only start after the first returned: the overlap
    # would be at most one switch interval (5 ms) against runs of ~0.5 s each.
    assert overlap > 0.5 * shorter, (spans, overlap)


def test_main_thread_runs_python_during_simulate():
    done = threading.Event()
    worker = threading.Thread(target=lambda: (aeroctl.simulate(SC), done.set()))
    ticks = 0
    worker.start()
    time.sleep(0.05)  # let the worker enter Rust
    while not done.is_set():
        ticks += 1
    worker.join()
    # With the GIL held by the worker this loop would advance only at 5 ms switch intervals.
    assert ticks > 10_000, ticks
