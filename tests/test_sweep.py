"""Tests for resumable parameter sweeps: grids, the Zarr store, Dask runs, kill and resume."""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import zarr
from typer.testing import CliRunner

import ballbalancer.sweep._run as sweep_run
from ballbalancer import RESULTS, Case, __version__, reference_case
from ballbalancer.analysis import MAP_FIELDS, summary_vector
from ballbalancer.cli import app
from ballbalancer.sweep import (
    GridAxis,
    SweepResult,
    chunk_shape,
    parse_grid,
    run_sweep,
    sweep_dataset,
)
from ballbalancer.sweep._store import block_points, chunk_blocks

runner = CliRunner()
COMMAND = [sys.executable, "-m", "ballbalancer"]
FIELDS = [f.name for f in MAP_FIELDS]
SPEED = "operation.speed=100:500:6"
TILT = "balancer.tilt=0 deg:3 deg:4"


@pytest.fixture(scope="module")
def case_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("case") / "reference.toml"
    path.write_text(reference_case().to_toml())
    return path


@pytest.fixture(scope="module")
def serial_store(tmp_path_factory: pytest.TempPathFactory, case_file: Path) -> SweepResult:
    """A 6 x 4 speed-tilt sweep, serial; chunks of 3 points leave a partial edge chunk."""
    case = Case.from_toml(case_file)
    axes = [parse_grid(SPEED, case), parse_grid(TILT, case)]
    out = tmp_path_factory.mktemp("serial") / "map.zarr"
    return run_sweep(case, axes, out, workers=0, chunk_points=3, progress=False)


def _assert_same_data(a: xr.Dataset, b: xr.Dataset) -> None:
    """Bit-identical data variables and coordinates (NaN equals NaN)."""
    assert set(a.data_vars) == set(b.data_vars) == {*FIELDS, "done", "checksum"}
    for name in [*a.data_vars, *a.coords]:
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
        assert a[name].dtype == b[name].dtype


# --- grids ---------------------------------------------------------------------------


def test_parse_grid_range_in_si_is_an_inclusive_linspace() -> None:
    axis = parse_grid("operation.speed=50:500:200", reference_case())
    assert axis.key == "operation.speed" and axis.dim == "operation_speed"
    np.testing.assert_array_equal(axis.values, np.linspace(50.0, 500.0, 200))
    assert axis.values.dtype == np.float64 and not axis.values.flags.writeable


def test_parse_grid_units_per_bound() -> None:
    case = reference_case()
    tilt = parse_grid("balancer.tilt=0 deg:5 deg:50", case)
    np.testing.assert_allclose(tilt.values, np.radians(np.linspace(0.0, 5.0, 50)), rtol=1e-15)
    speed = parse_grid("operation.speed=500 rpm:3000 rpm:100", case)
    np.testing.assert_allclose(speed.values[[0, -1]], [500 * math.pi / 30, 3000 * math.pi / 30])
    assert len(speed) == 100 and speed.units == "rad/s"
    mixed = parse_grid("rotor.eccentricity=0.1 mm:0.0005:5", case)  # a bare bound is SI
    np.testing.assert_allclose(mixed.values[[0, -1]], [1e-4, 5e-4])


def test_parse_grid_list_forms() -> None:
    case = reference_case()
    balls = parse_grid("balancer.balls=2,3,4", case)
    assert balls.values.dtype == np.int64 and balls.values.tolist() == [2, 3, 4]
    assert balls.units == "1"
    tilts = parse_grid("balancer.tilt=0 deg, 1 deg,2 deg", case)
    np.testing.assert_allclose(tilts.values, np.radians([0.0, 1.0, 2.0]))
    single = parse_grid("operation.speed=3000 rpm", case)
    assert len(single) == 1 and single.values[0] == pytest.approx(100 * math.pi)
    assert parse_grid("balancer.balls=2:6:3", case).values.tolist() == [2, 4, 6]


@pytest.mark.parametrize(
    ("spec", "fragments"),
    [
        ("operation.sped=50:500:10", ["unknown key 'operation.sped'",
                                      "did you mean 'operation.speed'", "balancer.tilt"]),
        ("rotor.colour=1,2", ["unknown key 'rotor.colour'", "sweepable keys are"]),
        ("support.torsional_damping_frame=1,2", ["not a number", "cannot be swept"]),
        ("operation.speed=50:500:0", ["COUNT '0'", "whole number from 1 to 10000000"]),
        ("operation.speed=50:500:2.5", ["COUNT '2.5'", "whole number from 1 to 10000000"]),
        ("operation.speed=50:500:1", ["COUNT 1", "single value"]),
        ("balancer.tilt=0 m:1 m:3", ["'0 m'", "must be an angle", "[length]"]),
        ("operation.speed=50 Hz:60 Hz:3", ["'50 Hz'", "ambiguous"]),
        ("rotor.mass=1 kg:2 parsec:3", ["'2 parsec'", "must be a mass"]),
        ("operation.speed=500:50:10", ["above STOP", "write the smaller bound first"]),
        ("balancer.tilt=2 deg,1 deg", ["strictly increasing"]),
        ("balancer.tilt=1 deg,1 deg", ["strictly increasing"]),
        ("operation.speed=0:100:3", ["operation.speed = 0.0", "must be > 0 rad/s"]),
        ("balancer.tilt=0 deg:95 deg:3", ["must be strictly between -90 deg and 90 deg"]),
        ("balancer.balls=2:5:3", ["whole number", "3.5"]),
        ("balancer.balls=2.0,3", ["value '2.0'", "whole number"]),
        ("balancer.balls=-1,1", ["must be a whole number between 0 and 32"]),
        ("operation.speed", ["expected KEY=START:STOP:COUNT or KEY=V1,V2"]),
        ("operation.speed=1:2", ["needs 3 parts, got 2"]),
    ],
)  # fmt: skip
def test_parse_grid_errors_name_the_spec_value_and_what_is_allowed(
    spec: str, fragments: list[str]
) -> None:
    with pytest.raises(ValueError) as info:
        parse_grid(spec, reference_case())
    message = str(info.value)
    assert message.startswith(f"grid {spec!r}"), message
    for fragment in fragments:
        assert fragment in message, message


def test_grid_axis_validation_and_equality() -> None:
    with pytest.raises(ValueError, match="strictly increasing"):
        GridAxis("operation.speed", [100.0, 100.0])
    with pytest.raises(ValueError, match="finite"):
        GridAxis("operation.speed", [100.0, math.nan])
    with pytest.raises(ValueError, match="at least one"):
        GridAxis("operation.speed", [])
    with pytest.raises(ValueError, match="whole numbers"):
        GridAxis("balancer.balls", [2, 2.5])
    with pytest.raises(ValueError, match="unknown key 'speed'"):
        GridAxis("speed", [1.0])
    a = GridAxis("operation.speed", [1.0, 2.0], spec="operation.speed=1:2:2")
    assert a == GridAxis("operation.speed", np.array([1.0, 2.0])) and hash(a) == hash(
        GridAxis("operation.speed", [1.0, 2.0])
    )
    assert a != GridAxis("operation.speed", [1.0, 3.0])


@pytest.mark.parametrize("shape", [(6, 4), (7,), (3, 5, 2), (100, 100), (1, 1)])
@pytest.mark.parametrize("points", [1, 3, 5, 64, 256, 10_000])
def test_chunks_tile_the_grid_in_c_order_runs(shape: tuple[int, ...], points: int) -> None:
    chunks = chunk_shape(shape, points)
    assert math.prod(chunks) <= points
    cover = np.zeros(shape, dtype=int)
    flat_starts = []
    for block in chunk_blocks(shape, chunks):
        cover[block] += 1
        index = np.ravel_multi_index([s.start for s in block], shape)
        last = np.ravel_multi_index([s.stop - 1 for s in block], shape)
        assert last - index + 1 == block_points(block)  # contiguous in C order
        flat_starts.append(index)
    assert np.all(cover == 1) and flat_starts == sorted(flat_starts)


# --- a small serial sweep ----------------------------------------------------------------


def test_serial_sweep_dataset_layout(serial_store: SweepResult, case_file: Path) -> None:
    result = serial_store
    assert result.status is RESULTS.successful
    assert (result.shape, result.n_points) == ((6, 4), 24)
    assert (result.n_computed, result.n_skipped) == (24, 0)
    ds = xr.open_zarr(result.path)
    assert ds.sizes == {"operation_speed": 6, "balancer_tilt": 4, "chunk": 12}
    assert set(ds.data_vars) == {*FIELDS, "done", "checksum"}
    for f in MAP_FIELDS:
        var = ds[f.name]
        assert var.dims == ("operation_speed", "balancer_tilt") and var.dtype == np.float64
        assert var.attrs["units"] == f.units and var.attrs["description"] == f.description
    assert ds["done"].dtype == np.uint8 and int(ds["done"].sum()) == 24
    np.testing.assert_array_equal(ds["operation_speed"].values, np.linspace(100.0, 500.0, 6))
    np.testing.assert_array_equal(
        ds["balancer_tilt"].values, parse_grid(TILT, reference_case()).values
    )
    assert ds["operation_speed"].attrs["units"] == "rad/s"
    assert ds["balancer_tilt"].attrs["units"] == "rad"
    attrs = ds.attrs
    assert attrs["grid"] == [SPEED, TILT]
    assert attrs["grid_keys"] == ["operation.speed", "balancer.tilt"]
    assert attrs["ballbalancer_version"] == __version__
    assert attrs["torsional_damping_frame"] == "rotating"
    assert attrs["rotor.mass"] == 1.0 and attrs["balancer.balls"] == 2
    assert attrs["support.torsional_damping_frame"] == "rotating"
    assert attrs["chunk_shape"] == [1, 3]
    xr.testing.assert_identical(sweep_dataset(result.path), result.to_xarray())


def test_serial_sweep_equals_summary_vector_at_every_point(serial_store: SweepResult) -> None:
    ds = serial_store.to_xarray().load()
    base = reference_case()
    for i, speed in enumerate(ds["operation_speed"].values):
        for j, tilt in enumerate(ds["balancer_tilt"].values):
            case = base.with_overrides({"operation.speed": float(speed),
                                        "balancer.tilt": float(tilt)})  # fmt: skip
            stored = np.array([ds[name].values[i, j] for name in FIELDS])
            np.testing.assert_array_equal(stored, summary_vector(case))
    assert np.isfinite(ds["whirl_without_balancer"].values).all()


def test_integer_axis_and_progress_bar(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    case = reference_case()
    axes = [parse_grid("balancer.balls=2", case), parse_grid("operation.speed=150:450:3", case)]
    result = run_sweep(case, axes, tmp_path / "balls.zarr", workers=0, chunk_points=2)
    assert "points" in capsys.readouterr().err  # the bar, on stderr
    ds = result.to_xarray()
    assert ds["balancer_balls"].dtype == np.int64 and ds["balancer_balls"].values.tolist() == [2]
    expected = summary_vector(case.with_overrides({"operation.speed": 450.0}))
    np.testing.assert_array_equal([ds[n].values[0, 2] for n in FIELDS], expected)


# --- refusals ---------------------------------------------------------------------------


def _sweep_cli(case_file: Path, out: Path, *extra: str):
    args = ["sweep", str(case_file), "--grid", SPEED, "--grid", TILT, "--out", str(out)]
    return runner.invoke(app, [*args, "--workers", "0", "--no-progress", *extra])


def test_cli_sweep_then_refusals(tmp_path: Path, case_file: Path) -> None:
    out = tmp_path / "cli.zarr"
    first = _sweep_cli(case_file, out, "--chunk-points", "6")
    assert first.exit_code == 0, first.output
    assert "24 points" in first.stdout and "computed 24, skipped 0" in first.stdout
    assert "xr.open_zarr" in first.stdout

    again = _sweep_cli(case_file, out)
    assert again.exit_code == 2
    assert "already exists" in again.stderr and "--resume" in again.stderr
    assert "remove it" in again.stderr

    other_grid = runner.invoke(app, ["sweep", str(case_file), "--grid", SPEED, "--grid",
                                     "balancer.tilt=0 deg:3 deg:5", "--out", str(out),
                                     "--resume", "--workers", "0"])  # fmt: skip
    assert other_grid.exit_code == 2
    assert "another grid of balancer.tilt" in other_grid.stderr, other_grid.stderr
    assert "4 values" in other_grid.stderr and "5 values" in other_grid.stderr

    other_keys = runner.invoke(app, ["sweep", str(case_file), "--grid", SPEED, "--out",
                                     str(out), "--resume", "--workers", "0"])  # fmt: skip
    assert other_keys.exit_code == 2 and "sweeps operation.speed, balancer.tilt" in (
        other_keys.stderr
    )

    other_case = _sweep_cli(case_file, out, "--resume", "--set", "rotor.mass=2 kg")
    assert other_case.exit_code == 2
    assert "another case: rotor.mass = 1.0 in the store, 2.0 now" in other_case.stderr

    other_chunks = _sweep_cli(case_file, out, "--resume", "--chunk-points", "12")
    assert other_chunks.exit_code == 2 and "--chunk-points" in other_chunks.stderr

    # the swept key's base value does not matter
    done = _sweep_cli(case_file, out, "--resume", "--set", "operation.speed=3000 rpm")
    assert done.exit_code == 0, done.output
    assert "computed 0, skipped 24" in done.stdout

    missing = _sweep_cli(case_file, tmp_path / "none.zarr", "--resume")
    assert missing.exit_code == 2 and "no sweep store" in missing.stderr

    foreign = tmp_path / "foreign.zarr"
    foreign.mkdir()
    not_store = _sweep_cli(case_file, foreign, "--resume")
    assert not_store.exit_code == 2 and "not a readable sweep store" in not_store.stderr


def test_cli_bad_grid_exits_2_without_traceback(tmp_path: Path, case_file: Path) -> None:
    result = runner.invoke(app, ["sweep", str(case_file), "--grid", "operation.speed=5:1:3",
                                 "--out", str(tmp_path / "x.zarr")])  # fmt: skip
    assert result.exit_code == 2
    assert result.stderr.startswith("error: grid 'operation.speed=5:1:3'")
    assert "Traceback" not in result.output and not (tmp_path / "x.zarr").exists()


def test_run_sweep_option_errors(tmp_path: Path) -> None:
    case = reference_case()
    speed = parse_grid(SPEED, case)
    with pytest.raises(ValueError, match="repeated: operation.speed"):
        run_sweep(case, [speed, speed], tmp_path / "a.zarr", workers=0)
    with pytest.raises(ValueError, match="at least one grid axis"):
        run_sweep(case, [], tmp_path / "a.zarr", workers=0)
    with pytest.raises(ValueError, match="must be 'serial' or the address"):
        run_sweep(case, [speed], tmp_path / "a.zarr", scheduler="threads")
    with pytest.raises(ValueError, match="whole number >= 0"):
        run_sweep(case, [speed], tmp_path / "a.zarr", workers=-1)
    with pytest.raises(ValueError, match="local cluster only"):
        run_sweep(case, [speed], tmp_path / "a.zarr", workers=2, scheduler="tcp://1.2.3.4:1")
    with pytest.raises(ValueError, match="chunk_points"):
        run_sweep(case, [speed], tmp_path / "a.zarr", workers=0, chunk_points=0)
    # a joint constraint, checked at the grid's corners before anything runs
    inertia = [GridAxis("rotor.inertia_polar", [1e-3, 5e-3]),
               GridAxis("rotor.inertia_transverse", [2e-3, 3e-3])]  # fmt: skip
    with pytest.raises(ValueError, match="inertia_polar"):
        run_sweep(case, inertia, tmp_path / "b.zarr", workers=0)
    assert not list(tmp_path.iterdir())


def test_sweep_is_a_command_of_the_app() -> None:
    names = [info.name for info in app.registered_commands]
    assert names.count("sweep") == 1


# --- interruption and resume -------------------------------------------------------------


def test_ctrl_c_keeps_finished_chunks_and_resume_completes(
    tmp_path: Path, serial_store: SweepResult, monkeypatch: pytest.MonkeyPatch
) -> None:
    case = reference_case()
    axes = [parse_grid(SPEED, case), parse_grid(TILT, case)]
    real = sweep_run.compute_block
    calls = []

    def interrupted_on_third(*args):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(*args)

    monkeypatch.setattr(sweep_run, "compute_block", interrupted_on_third)
    out = tmp_path / "cut.zarr"
    first = run_sweep(case, axes, out, workers=0, chunk_points=3, progress=False)
    assert first.status is RESULTS.interrupted and "resume=True" in first.message
    assert first.n_computed == 4  # chunks of (1, 3) points: the first row's 3 + 1
    assert int(xr.open_zarr(out)["done"].sum()) == 4
    monkeypatch.setattr(sweep_run, "compute_block", real)
    second = run_sweep(case, axes, out, resume=True, workers=0, progress=False)
    assert second.status is RESULTS.successful
    assert (second.n_computed, second.n_skipped) == (20, 4)
    _assert_same_data(second.to_xarray().load(), serial_store.to_xarray().load())


# --- Dask ---------------------------------------------------------------------------------


@pytest.mark.slow
def test_local_cluster_is_bit_identical_to_serial(
    tmp_path: Path, serial_store: SweepResult
) -> None:
    case = reference_case()
    axes = [parse_grid(SPEED, case), parse_grid(TILT, case)]
    result = run_sweep(case, axes, tmp_path / "dask.zarr", workers=2, chunk_points=3,
                       progress=False)  # fmt: skip
    assert result.status is RESULTS.successful and result.n_computed == 24
    _assert_same_data(result.to_xarray().load(), serial_store.to_xarray().load())


@pytest.mark.slow
def test_external_cluster_is_bit_identical_to_serial(
    tmp_path: Path, serial_store: SweepResult
) -> None:
    from distributed import LocalCluster

    case = reference_case()
    axes = [parse_grid(SPEED, case), parse_grid(TILT, case)]
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster:
        result = run_sweep(case, axes, tmp_path / "ext.zarr", scheduler=cluster.scheduler_address,
                           chunk_points=3, progress=False)  # fmt: skip
        # run_sweep connected to the cluster and left it running
        assert cluster.status.name == "running"
    assert result.n_computed == 24
    _assert_same_data(result.to_xarray().load(), serial_store.to_xarray().load())


def test_unreachable_scheduler_is_a_clear_error(tmp_path: Path) -> None:
    """... and leaves no store behind (it held nothing), so the same command can be run
    again once the scheduler is up."""
    import dask

    case = reference_case()
    with (
        dask.config.set({"distributed.comm.timeouts.connect": "1s"}),
        pytest.raises(ConnectionError, match="cannot connect to the Dask scheduler"),
    ):
        run_sweep(case, [parse_grid(SPEED, case)], tmp_path / "c.zarr",
                  scheduler="tcp://127.0.0.1:9", progress=False)  # fmt: skip
    assert not (tmp_path / "c.zarr").exists()


# --- SIGKILL and resume --------------------------------------------------------------------


def _done_points(path: Path) -> int | None:
    """Points marked done, read while another process writes (None: no store yet)."""
    try:
        return int(np.asarray(zarr.open_group(path, mode="r")["done"][:]).sum())
    except Exception:  # the store is being created; try again
        return None


@pytest.mark.slow
def test_sigkill_then_resume_equals_an_uninterrupted_run(tmp_path: Path, case_file: Path) -> None:
    case = reference_case()
    critical = case.critical_speed
    speed = f"operation.speed={0.5 * critical!r}:{5 * critical!r}:40"
    tilt = "balancer.tilt=0 deg:5 deg:100"
    chunk = 200  # 2 rows of 100: 20 chunks of ~0.3 s each
    out = tmp_path / "killed.zarr"
    args = ["sweep", str(case_file), "--grid", speed, "--grid", tilt, "--out", str(out),
            "--workers", "0", "--chunk-points", str(chunk), "--no-progress"]  # fmt: skip
    proc = subprocess.Popen([*COMMAND, *args], env=dict(os.environ),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip
    total = 4000
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            done = _done_points(out)
            if done is not None and done >= 3 * chunk:
                break
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        else:
            pytest.fail("the sweep made no progress in 120 s")
        proc.send_signal(signal.SIGKILL)
    finally:
        proc.kill()
        proc.communicate()
    killed_at = _done_points(out)
    assert killed_at is not None and 3 * chunk <= killed_at < total - 3 * chunk, killed_at

    # no chunk is marked done with missing data
    ds = xr.open_zarr(out).load()
    assert np.all(np.isfinite(ds["whirl_without_balancer"].values[ds["done"].values == 1]))

    resumed = runner.invoke(app, [*args, "--resume"])
    assert resumed.exit_code == 0, resumed.output
    skipped = int(re.search(r"skipped (\d+)", resumed.stdout).group(1))
    assert skipped == killed_at > 0
    assert f"computed {total - skipped}," in resumed.stdout

    axes = [parse_grid(speed, case), parse_grid(tilt, case)]
    whole = run_sweep(case, axes, tmp_path / "whole.zarr", workers=0, chunk_points=chunk,
                      progress=False)  # fmt: skip
    _assert_same_data(xr.open_zarr(out).load(), whole.to_xarray().load())


# --- damaged stores and a second writer (issue 15, item 6) --------------------------------


def _small_store(tmp_path: Path, case_file: Path) -> tuple[Case, list, Path]:
    case = Case.from_toml(case_file)
    axes = [parse_grid(SPEED, case), parse_grid(TILT, case)]
    out = tmp_path / "map.zarr"
    run_sweep(case, axes, out, workers=0, chunk_points=3, progress=False)
    return case, axes, out


def test_resume_recomputes_deleted_and_garbled_chunks(tmp_path: Path, case_file: Path) -> None:
    """A deleted data chunk read as NaN (a false 'no stable state') and a garbled one raised a
    zstd traceback; both are now found by their checksums and computed again, to the same
    values."""
    case, axes, out = _small_store(tmp_path, case_file)
    before = xr.open_zarr(out).load()
    chunk_files = sorted(
        p for p in (out / "best_whirl").rglob("*") if p.is_file() and "c" in p.parts
    )
    assert len(chunk_files) == 12
    chunk_files[0].unlink()
    chunk_files[3].write_bytes(b"not a zstd frame" * 4)
    result = run_sweep(case, axes, out, resume=True, workers=0, progress=False)
    assert result.n_computed == 4 and "2 damaged chunks" in result.message  # 2 points each
    _assert_same_data(before, xr.open_zarr(out).load())
    again = run_sweep(case, axes, out, resume=True, workers=0, progress=False)
    assert again.n_computed == 0 and "damaged" not in again.message


def test_a_second_writer_is_refused(tmp_path: Path, case_file: Path) -> None:
    """Another process holding the store's writer lock: the resume is refused by name; once
    that process ends (even killed), the lock is free."""
    import subprocess
    import sys

    case, axes, out = _small_store(tmp_path, case_file)
    holder = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time, filelock; lock = filelock.FileLock(sys.argv[1]); lock.acquire(); "
            "print('held', flush=True); time.sleep(60)",
            str(out / "writer.lock"),
        ],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert holder.stdout is not None and holder.stdout.readline().strip() == "held"
        with pytest.raises(ValueError, match="being written by another process"):
            run_sweep(case, axes, out, resume=True, workers=0, progress=False)
    finally:
        holder.kill()
        holder.wait()
        if holder.stdout is not None:
            holder.stdout.close()
    assert run_sweep(case, axes, out, resume=True, workers=0, progress=False).status.success


def test_a_long_axis_is_checked_fast_and_every_value_still_counts() -> None:
    """10⁶ values: each is checked against the registry, 256 as whole cases, in seconds
    (a case for each took minutes, with nothing on screen); a bad value anywhere on the
    axis is still named."""
    from ballbalancer.sweep._grid import check_axes

    case = reference_case()
    started = time.perf_counter()
    check_axes(case, [parse_grid("operation.speed=50:500:1000000", case)])
    assert time.perf_counter() - started < 10
    with pytest.raises(ValueError, match="tilt"):
        check_axes(case, [parse_grid("balancer.tilt=0:1.6:100001", case)])
