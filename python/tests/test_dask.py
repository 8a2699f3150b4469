"""The Dask executor on a real LocalCluster (worker processes over TCP on loopback), against the
reference executor, ``aeroctl sweep --jobs 2`` (the rayon sweep of the CLI): the same file byte
for byte, also after killing a worker and after killing the client and rerunning.

Needs ``dask[distributed]`` (``pip install ./python[dask]``; ``python/test.sh`` installs it)."""

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import distributed
import pytest

import aeroctl
from aeroctl import cluster as aero_cluster

# 16 cases of a short open-loop simulation (~0.1 s each): the classes of the test.
OVER = ["simulation.samples=300"]
GRID = ["actuator.location=0.3,0.4,0.5,0.6,0.7,0.8,0.9,1.0", "disturbance.scale=1,2"]
SC = aeroctl.Scenario("harmonic", OVER)


def _cli_args(out):
    args = ["sweep", "--stage", "simulate"]
    for o in OVER:
        args += ["--set", o]
    for g in GRID:
        args += ["--grid", g]
    return args + ["--out", out]


@pytest.fixture(scope="module")
def reference(cli, tmp_path_factory):
    """The rayon sweep's file (the reference): ``aeroctl sweep --jobs 2``."""
    out = tmp_path_factory.mktemp("ref") / "rayon.jsonl"
    cli(_cli_args(out) + ["--jobs", 2])
    return out.read_bytes()


def _local_cluster():
    return distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, protocol="tcp", host="127.0.0.1",
        dashboard_address=":0",
    )


@pytest.fixture(scope="module")
def client():
    with _local_cluster() as c, distributed.Client(c) as cl:
        assert len(cl.scheduler_info()["workers"]) == 2
        assert cl.scheduler.address.startswith("tcp://127.0.0.1:")
        yield cl


def _rows(data: bytes):
    lines = [json.loads(x) for x in data.decode().splitlines()]
    return lines[0], lines[1:]


def test_dask_file_is_the_rayon_file(client, reference, tmp_path):
    out = tmp_path / "dask.jsonl"
    rows = aeroctl.sweep(GRID, scenario=SC, stage="simulate", out=out, executor="dask",
                         client=client, chunk=3)
    data = out.read_bytes()
    # Same header, same rows, same bytes; sorted by index (they already are) nothing moves.
    assert data == reference
    header, ref_rows = _rows(reference)
    _, dask_rows = _rows(data)
    assert header["cases"] == 16 and len(dask_rows) == 16
    assert sorted(dask_rows, key=lambda r: r["index"]) == ref_rows
    assert all(r["error"] is None and r["open_loop_amplitude"] > 0 for r in dask_rows)
    if not isinstance(rows, list):  # pandas installed
        rows = rows.to_dict("records")
    assert [r["open_loop_amplitude"] for r in rows] == [r["open_loop_amplitude"] for r in ref_rows]


def test_rerun_skips_finished_cases(client, reference, tmp_path):
    out = tmp_path / "s.jsonl"
    out.write_bytes(b"".join(reference.splitlines(keepends=True)[:6]))  # header + 5 rows
    plan = aeroctl.grid_cases(GRID, SC, "simulate")
    r = aero_cluster.sweep(plan, out, client=client, chunk=2)
    assert (r["ran"], r["skipped"]) == (11, 5)
    assert out.read_bytes() == reference


def test_grid_cases_and_run_case_are_the_sweep(reference):
    plan = aeroctl.grid_cases(GRID, SC, "simulate")
    header, rows = _rows(reference)
    assert len(plan) == 16 and json.loads(plan.header) == header
    assert [plan[i] for i in range(16)] == [r["overrides"] for r in rows]
    assert plan[-1] == rows[-1]["overrides"]
    assert plan.id == aeroctl.grid_cases(GRID, SC, "simulate").id != aeroctl.grid_cases(GRID, SC).id
    for i in (0, 7, 15):
        assert aeroctl.run_case(SC, plan[i], "simulate", index=i) == rows[i]
    # Sized, not expanded: a trillion cases need yes, and are then decoded on demand.
    with pytest.raises(aeroctl.ScenarioError, match="--yes"):
        aeroctl.grid_cases(["identification.seed=1..1000000000000"])
    big = aeroctl.grid_cases(["identification.seed=1..1000000000000"], yes=True)
    assert len(big) == 10**12 and big[10**12 - 1] == ["identification.seed=1000000000000"]


def test_a_dict_grid_is_formatted_by_rust_like_the_cli():
    plan = aeroctl.grid_cases({"actuator.location": [0.3, 1.0], "disturbance.scale": range(1, 3)})
    assert plan.grid == ["actuator.location=0.3,1.0", "disturbance.scale=1,2"]
    with pytest.raises(aeroctl.InputError, match="contains ','"):
        aeroctl.grid_cases({"beam.stiffness": ["a,b"]})


def _worker_pids(cl):
    return cl.run(os.getpid)


def test_killing_a_worker_mid_sweep_still_gives_every_row_once(reference, tmp_path):
    out = tmp_path / "s.jsonl"
    with _local_cluster() as c, distributed.Client(c) as cl:
        pids = _worker_pids(cl)
        victim = sorted(pids.values())[0]
        killed = {}

        def killer():
            while not out.exists() or out.read_bytes().count(b"\n") < 4:
                time.sleep(0.005)
            killed["rows on file"] = out.read_bytes().count(b"\n") - 1
            os.kill(victim, signal.SIGKILL)

        t = threading.Thread(target=killer, daemon=True)
        t.start()
        aeroctl.sweep(GRID, scenario=SC, stage="simulate", out=out, executor="dask", client=cl, chunk=1)
        t.join(5)
        assert 3 <= killed["rows on file"] < 16, killed  # the kill landed mid-sweep
        assert victim not in _worker_pids(cl).values()  # the nanny started a new worker
    assert out.read_bytes() == reference


def _module_cli(*args, **kw):
    return subprocess.Popen(
        [sys.executable, "-m", "aeroctl", *map(str, args)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw,
    )


def test_killing_the_client_then_rerunning_gives_every_row_once(client, reference, tmp_path):
    out = tmp_path / "s.jsonl"
    args = _cli_args(out) + ["--scheduler", client.scheduler.address, "--chunk", 1, "--no-progress"]
    p = _module_cli(*args)
    t0 = time.monotonic()
    while (not out.exists() or out.read_bytes().count(b"\n") < 4) and time.monotonic() - t0 < 120:
        assert p.poll() is None, p.communicate()
        time.sleep(0.005)
    p.send_signal(signal.SIGKILL)
    p.wait()
    partial = out.read_bytes()
    assert len(partial) < len(reference) and reference.startswith(partial)
    p = _module_cli(*args)
    stdout, stderr = p.communicate(timeout=300)
    assert p.returncode == 0, stderr
    skipped = partial.count(b"\n") - 1
    assert f"{16 - skipped} cases run, {skipped} already in" in stdout
    assert out.read_bytes() == reference


def test_the_module_cli_takes_the_sweep_flags(reference, tmp_path):
    out = tmp_path / "s.jsonl"
    p = _module_cli(*_cli_args(out), "--local-workers", 2, "--no-progress")
    stdout, stderr = p.communicate(timeout=300)
    assert p.returncode == 0, stderr
    assert "16 cases run, 0 already in" in stdout
    assert out.read_bytes() == reference


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_scheduler_is_a_clear_error_in_time_and_writes_nothing(tmp_path):
    out = tmp_path / "s.jsonl"
    address = f"tcp://127.0.0.1:{_free_port()}"
    t0 = time.monotonic()
    with pytest.raises(aero_cluster.SchedulerError, match="cannot reach the Dask scheduler"):
        aeroctl.sweep(GRID, scenario=SC, stage="simulate", out=out, executor="dask",
                      scheduler=address, timeout=2)
    assert time.monotonic() - t0 < 15
    assert not out.exists()
    p = _module_cli(*_cli_args(out), "--scheduler", address, "--timeout", 2)
    _, stderr = p.communicate(timeout=60)
    assert p.returncode == 1
    assert stderr.startswith("error: cannot reach the Dask scheduler") and stderr.count("\n") == 1
    assert not out.exists()


def test_a_worker_with_another_version_is_refused(client, tmp_path, monkeypatch):
    out = tmp_path / "s.jsonl"
    # The client claims another version; the workers run the real one and refuse the tasks.
    monkeypatch.setattr(aero_cluster._core, "__version__", "0.0.0-other")
    with pytest.raises(aero_cluster.WorkerVersionError, match="0.0.0-other"):
        aeroctl.sweep(GRID, scenario=SC, stage="simulate", out=out, executor="dask",
                      client=client, retries=0)
    assert out.read_text().count("\n") == 1  # the header only: no row of a foreign build


def test_another_sweeps_file_is_refused(client, reference, tmp_path):
    out = tmp_path / "s.jsonl"
    out.write_bytes(reference)
    with pytest.raises(aeroctl.ScenarioError, match="different sweep"):
        aeroctl.sweep(GRID, scenario=SC, stage="identify", out=out, executor="dask", client=client)
    assert out.read_bytes() == reference


def test_a_second_writer_is_refused_while_one_holds_the_file(tmp_path):
    plan = aeroctl.grid_cases(GRID, SC, "simulate")
    out = tmp_path / "s.jsonl"
    with plan.open(out):
        with pytest.raises(BlockingIOError, match="being written by another sweep"):
            aeroctl.sweep(GRID, scenario=SC, stage="simulate", out=out, jobs=1)


def test_a_failing_case_is_a_row_with_error(client, cli, tmp_path):
    # A valid scenario whose simulation fails (Newton diverges under a 1e15 load): its row
    # carries the error, the other case is computed, the sweep completes — as in the CLI.
    grid = ["disturbance.scale=1,1e15"]
    out = tmp_path / "s.jsonl"
    aeroctl.sweep(grid, scenario=SC, stage="simulate", out=out, executor="dask", client=client)
    _, rows = _rows(out.read_bytes())
    assert rows[0]["error"] is None and rows[0]["open_loop_amplitude"] > 0
    assert "Newton" in rows[1]["error"] and rows[1]["open_loop_amplitude"] is None
    ref = tmp_path / "ref.jsonl"
    cli(["sweep", "--stage", "simulate", "--set", OVER[0], "--grid", grid[0], "--out", ref])
    assert out.read_bytes() == ref.read_bytes()


def test_parquet_holds_the_rows(client, reference, tmp_path):
    pandas = pytest.importorskip("pandas")
    pytest.importorskip("pyarrow")
    out, pq = tmp_path / "s.jsonl", tmp_path / "s.parquet"
    aeroctl.sweep(GRID, scenario=SC, stage="simulate", out=out, executor="dask", client=client,
                  parquet=pq)
    table = pandas.read_parquet(pq)
    _, rows = _rows(reference)
    assert table["index"].tolist() == list(range(16))
    assert table["open_loop_amplitude"].tolist() == [r["open_loop_amplitude"] for r in rows]
    assert [list(o) for o in table["overrides"]] == [r["overrides"] for r in rows]
