"""A long run shows progress, stops on Ctrl-C keeping what it reached, and is resumed
(issue 15: "long work shows progress, can be interrupted and resumed, and loses nothing")."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from ballbalancer import reference_case
from ballbalancer.cli import app
from ballbalancer.compiled import CHECK_EVERY
from ballbalancer.transient import SpeedProfile, read_run, resume_run, simulate

runner = CliRunner()

_RAMP = SpeedProfile.ramp(50.0, 150.0, 30.0)


def _stop_after(when: float, seen: list[float]):
    def progress(t: float) -> None:
        seen.append(t)
        if t > when:
            raise KeyboardInterrupt  # a watcher's way to stop the run, as Ctrl-C does

    return progress


def test_a_stopped_run_keeps_its_samples_and_resumes_to_the_uninterrupted_run(
    tmp_path: Path,
) -> None:
    """A run-up through the critical speed stopped at t ≈ 25 s keeps its 250-odd samples
    (exactly the uninterrupted run's), reads back from its file bit for bit, and resumed
    from its last sample equals the uninterrupted run to 1e-6 (rtol 1e-8 over 35 s; the
    first step is chosen again at the resume time), with the same outcome."""
    case = reference_case()
    whole = simulate(case, 60.0, samples=601, profile=_RAMP)
    seen: list[float] = []
    part = simulate(case, 60.0, samples=601, profile=_RAMP, progress=_stop_after(25.0, seen))
    assert part.status.name == "interrupted" and "interrupted at t =" in part.message
    assert 25.0 < part.t_final < 60.0 and len(seen) >= 2 and seen == sorted(seen)
    done = len(part.times)
    assert 250 <= done < 601 and part.times[-1] <= part.t_final
    np.testing.assert_array_equal(part.states, whole.states[:done])  # the same steps
    path = part.save(tmp_path / "part.nc")
    back = read_run(path, case, _RAMP, part.options)
    np.testing.assert_array_equal(back.states, part.states)
    finished = resume_run(back, 60.0, samples=601)
    assert finished.status.name == "successful" and "resumed at t = " in finished.message
    np.testing.assert_array_equal(finished.times, whole.times)
    np.testing.assert_allclose(finished.states, whole.states, rtol=0, atol=1e-6)
    assert finished.outcome is not None and whole.outcome is not None
    assert finished.outcome.kind == whole.outcome.kind == "equilibrium"


def test_resume_refuses_another_case_profile_grid_or_a_finished_run(tmp_path: Path) -> None:
    case = reference_case()
    part = simulate(case, 60.0, samples=601, profile=_RAMP, progress=_stop_after(5.0, []))
    path = part.save(tmp_path / "part.nc")
    other = case.with_overrides({"rotor.mass": 11.0})
    with pytest.raises(ValueError, match=r"rotor\.mass"):
        read_run(path, other, _RAMP, part.options)
    touching = case.with_overrides({"balancer.ball_radius": "5 mm"})
    with pytest.raises(ValueError, match=r"ball_radius"):  # a parameter the file lacks
        read_run(path, touching, _RAMP, part.options)
    still = case.with_overrides(  # given, though it changes nothing
        {"environment.gravity": 0.0, "environment.gravity_direction": "-spin"}
    )
    run = simulate(still, 60.0, samples=601, profile=_RAMP, progress=_stop_after(5.0, []))
    with pytest.raises(ValueError, match=r"environment\.gravity .* this case leaves out"):
        read_run(run.save(tmp_path / "still.nc"), case, _RAMP, part.options)
    with pytest.raises(ValueError, match="speed profile"):
        read_run(path, case, SpeedProfile.constant(100.0), part.options)
    with pytest.raises(ValueError, match="--samples"):
        resume_run(part, 60.0, samples=1001)
    finished = simulate(case, 2.0, samples=21)
    with pytest.raises(ValueError, match="nothing to resume"):
        resume_run(finished, 2.0, samples=21)
    (tmp_path / "junk.nc").write_text("not a run")
    with pytest.raises(ValueError, match="not a run written by simulate"):
        read_run(tmp_path / "junk.nc", case, _RAMP, part.options)


_SIGINT_SCRIPT = textwrap.dedent(
    """
    import os, signal, threading, time
    from ballbalancer import reference_case
    from ballbalancer.transient import simulate

    case = reference_case()
    simulate(case, 2.0)
    sent = []

    def progress(t):  # a real SIGINT, delivered while the compiled run goes on
        if t > 100 and not sent:
            sent.append(t)
            os.kill(os.getpid(), signal.SIGINT)

    run = simulate(case, 3000.0, progress=progress)
    print("watched", run.status.name, run.t_final < 3000, flush=True)
    threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    start = time.perf_counter()
    try:
        simulate(case, 3000.0)
    except KeyboardInterrupt:
        print("unwatched KeyboardInterrupt", time.perf_counter() - start < 2.0, flush=True)
    """
)


def test_ctrl_c_stops_a_compiled_run_within_its_check_interval() -> None:
    """A real SIGINT: with a progress callback the run returns ``interrupted``; without
    one, ``KeyboardInterrupt`` is raised within a check interval (the 3000 s run takes
    ~4 s; the signal comes at 0.3 s), not at the end of the compiled call."""
    assert CHECK_EVERY <= 4096
    done = subprocess.run(
        [sys.executable, "-c", _SIGINT_SCRIPT], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert "watched interrupted True" in lines, done.stdout
    assert "unwatched KeyboardInterrupt True" in lines, done.stdout


def test_cli_simulate_interrupted_writes_its_run_and_resume_finishes_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``simulate --out`` stopped mid-run exits 130 with the partial run written and says
    how to resume; ``--resume`` (the same command) exits 0 with the whole run; resuming a
    finished run, or without the file, exits 2."""
    import ballbalancer.cli._simulate as command

    out = tmp_path / "run.nc"
    args = ["simulate", "examples/reference.toml", "--t-end", "200", "--samples", "401"]
    monkeypatch.setattr(command, "_ignore", _stop_after(60.0, []))
    monkeypatch.setattr(command, "_BAR_FROM", float("inf"))
    stopped = runner.invoke(app, [*args, "--out", str(out)])
    assert stopped.exit_code == 130, stopped.output
    assert "--resume finishes it" in stopped.output
    case = reference_case()
    saved = read_run(out, case, SpeedProfile.constant(case.operation.speed), _options())
    assert saved.status.name == "interrupted" and 60.0 < saved.t_final < 200.0
    monkeypatch.undo()
    resumed = runner.invoke(app, [*args, "--out", str(out), "--resume"])
    assert resumed.exit_code == 0, resumed.output
    assert "resumed at t =" in resumed.output
    again = runner.invoke(app, [*args, "--out", str(out), "--resume"])
    assert again.exit_code == 2 and "nothing to resume" in again.output
    missing = runner.invoke(app, [*args, "--out", str(tmp_path / "none.nc"), "--resume"])
    assert missing.exit_code == 2 and "--resume" in missing.output


def _options():
    from ballbalancer.transient import IntegratorOptions

    return IntegratorOptions()
