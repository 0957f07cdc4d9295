"""Bad input on every command, as a careless new user gives it (a trial of ~150 command
lines): each is refused before any work with exit status 2, a message naming the option,
the value and what is allowed, and no traceback; numerical failures are statuses; an
unexpected error is said to be a bug in one line.  The work is replaced by a function that
fails the test if it is called (the ``no_work`` fixture, ``conftest.py``), where the refusal
must come first.  More in ``test_cli_refusals_more.py``."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ballbalancer.cli import app
from helpers import REFERENCE, refused

SPEED_RANGE = ["--param", "operation.speed", "--from", "200", "--to", "300"]


def test_an_output_named_for_another_format_is_refused_first(tmp_path, no_work) -> None:
    """Each output's format is fixed by the command, so its name must say it; before, a
    figure's unknown suffix failed in matplotlib after the whole computation, and
    ``simulate --out run.zarr`` wrote NetCDF under a Zarr name."""
    figure = str(tmp_path / "p.xyz")
    for args, option, suffix in (
        (
            [
                "continue",
                REFERENCE,
                *SPEED_RANGE,
                "--second",
                "balancer.tilt=0.5:2",
                "--plot",
                figure,
            ],
            "--plot",
            ".png",
        ),
        (["steady", REFERENCE, "--plot", figure], "--plot", ".svg"),
        (["cycles", REFERENCE, "--plot", str(tmp_path / "noext")], "--plot", ".pdf"),
        (
            ["simulate", REFERENCE, "--t-end", "1", "--out", str(tmp_path / "r.zarr")],
            "--out",
            ".nc",
        ),
        (["report", REFERENCE, "-o", str(tmp_path / "r.pdf")], "--output", ".html"),
        (
            [
                "sweep",
                REFERENCE,
                "--grid",
                "operation.speed=100,200",
                "--out",
                str(tmp_path / "s.nc"),
            ],
            "--out",
            ".zarr",
        ),
    ):
        refused(args, option, suffix)
    csv = tmp_path / "r.csv"
    response = ["response", REFERENCE, "--from", "100", "--to", "300"]
    refused([*response, "--plot", figure, "--csv", str(csv)], "--plot")
    assert not csv.exists() and list(tmp_path.iterdir()) == []


def test_an_output_is_never_the_case_file_nor_another_output(tmp_path, no_work) -> None:
    case = tmp_path / "case.toml"
    case.write_text(Path(REFERENCE).read_text())
    before = case.read_text()
    refused(["simulate", str(case), "--t-end", "1", "--out", str(case)], "is the case file")
    twice = str(tmp_path / "a.png")
    args = ["campbell", str(case), "--from", "100", "--to", "300", "--modes", "200"]
    args += ["--plot", twice, "--modes-plot", twice]
    refused(args, "--modes-plot", "is also the --plot path")
    assert case.read_text() == before


def test_stores_go_into_existing_writable_folders_only(tmp_path, no_work) -> None:
    """``sweep`` and ``basins --grid`` took a missing folder (created it) or a file as the
    store's folder (NotADirectoryError with a traceback); now they are refused as the file
    outputs are, and nothing is created."""
    afile = tmp_path / "afile"
    afile.write_text("")
    grid = ["--grid", "operation.speed=100,200"]
    for target, words in (
        (afile / "s.zarr", "is a file, not a folder"),
        (tmp_path / "missing" / "s.zarr", "does not exist"),
        (Path("/proc/s.zarr"), "cannot write in the folder /proc"),
    ):
        refused(["sweep", REFERENCE, *grid, "--out", str(target)], "--out", words)
        refused(["basins", REFERENCE, *grid, "--out", str(target)], "--out", words)
    assert not (tmp_path / "missing").exists()
    refused(["sweep", REFERENCE, *grid, "--out", ""], "--out", "give the name")


def test_options_out_of_range_name_the_option(no_work) -> None:
    for args, words in (
        (["basins", REFERENCE, "--units", "bogus"], ("--units", "rpm")),
        (["basins", REFERENCE, "--workers", "-2"], ("--workers -2", ">= 0")),
        (["basins", REFERENCE, "--seed", "-1"], ("--seed = -1", "≥ 0")),
        (["cycles", REFERENCE, "--limit", "-1"], ("--limit -1.0",)),
        (["report", REFERENCE, "-o", "r.html", "--duration", "1e12"], ("--duration", "1e+09")),
        (
            ["simulate", REFERENCE, "--t-end", "1", "--until-settled", "1e12"],
            ("--until-settled", "1e+09"),
        ),
        (
            ["simulate", REFERENCE, "--t-end", "10", "--until-settled", "5"],
            ("--until-settled", "limit = 5.0 s", ">= --t-end = 10.0 s"),
        ),
        (["simulate", REFERENCE, "--t-end", "1", "--rtol", "0"], ("--rtol 0.0",)),
        (["simulate", REFERENCE, "--t-end", "1", "--resume"], ("--resume: give --out",)),
        (
            ["simulate", REFERENCE, "--t-end", "1", "--ramp", "100:200:1e20"],
            ("--ramp DURATION",),
        ),
        (
            ["continue", REFERENCE, *SPEED_RANGE, "--second", "operation.speed=1:2"],
            ("--second", "another parameter"),
        ),
        (["derive", "--balls", "2", "--frame", ""], ("--frame ''", "rotating")),
        (
            ["check", REFERENCE, "--set", "balancer.contact_stiffness=1e9"],
            ("contact_stiffness", "needs ball_radius"),
        ),
        (["check", ""], ("is a folder",)),
        (["steady", REFERENCE, "--points", "5"], ("--points 5", "--to")),
    ):
        message = refused(args, *words)
        assert "(or 0)" not in message and "pip install" not in message


def test_a_start_beyond_the_blow_up_bounds_is_bad_input() -> None:
    """A tilt of 2 rad started the run, which then stopped as blown up (exit status 1):
    the start is refused as input."""
    args = ["simulate", REFERENCE, "--t-end", "1", "--initial", "gamma1=2"]
    refused(args, "initial gamma1 = 2.0", "1.5708 rad")


def test_basin_starts_beyond_the_blow_up_bounds_are_bad_input() -> None:
    """``--rotor-spread 1e9`` drew starts 500 km off the axis, and every run "did not
    settle"."""
    args = ["basins", REFERENCE, "--samples", "2", "--rotor-spread", "1e9"]
    refused(args, "--rotor-spread = 1000000000.0", "blown up")


def test_design_variables_are_checked_against_the_registry(no_work) -> None:
    """Before, ``balls=1..40`` started a 15-minute run past the 32-ball limit, a key given
    twice ended in ``zip() argument 2 is longer``, ``1.5..3`` in ``invalid literal for
    int()``, and ``--seed -1`` in NumPy's words."""
    band = ["--band", "200:300"]
    mass = ["--vary", "balancer.ball_mass=5 g:60 g"]
    for extra, words in (
        (["--vary", "balancer.balls=1..40"], ("--vary balancer.balls = 40", "32")),
        (["--vary", "balancer.balls=1.5..3"], ("A..B takes whole numbers",)),
        (mass, ("--vary balancer.ball_mass", "varied twice")),
        (["--seed", "-1"], ("--seed -1",)),
    ):
        refused(["design", REFERENCE, *mass, *extra, *band], *words)


def test_a_resume_from_a_junk_file_says_what_it_is(tmp_path) -> None:
    junk = tmp_path / "junk.nc"
    junk.write_text("junk")
    args = ["simulate", REFERENCE, "--t-end", "1", "--resume", "--out", str(junk)]
    message = refused(args, "not a run written by simulate --out")
    assert "pip install" not in message


def test_no_cycles_draw_an_empty_figure() -> None:
    """``cycles --plot`` with no cycle found stopped on IndexError: the figure of no
    orbits is the unit circle, saying so."""
    from ballbalancer.plot import plot_floquet

    figure = plot_floquet([], labels=[])
    (axes,) = figure.axes
    assert [t.get_text() for t in axes.texts] == ["no periodic orbits"]
    assert axes.get_legend() is None


def test_the_compile_help_names_every_task() -> None:
    from ballbalancer.compiled import TASKS

    result = CliRunner().invoke(app, ["compile", "--help"], terminal_width=200)
    words = " ".join(result.output.split())
    assert all(name in words for name in TASKS)


def test_an_unexpected_error_is_reported_as_a_bug(monkeypatch, capsys, tmp_path) -> None:
    """A bug in a command (here one put there) ends in one line on stderr that says so,
    exit status 1, and its traceback in a file; with BALLBALANCER_TRACEBACK set it is
    raised as it is."""
    import tempfile

    import ballbalancer.cli._check as check_module
    from ballbalancer.cli import main
    from ballbalancer.cli._app import TRACEBACK_VARIABLE

    def broken(*_args, **_kwargs):
        raise RuntimeError("put here by the test")

    monkeypatch.setattr(check_module, "load_case_or_exit", broken)
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.setattr(sys, "argv", ["ballbalancer", "check", REFERENCE])
    monkeypatch.delenv(TRACEBACK_VARIABLE, raising=False)
    with pytest.raises(SystemExit) as stopped:
        main()
    assert stopped.value.code == 1
    error = capsys.readouterr().err
    assert "an internal error, RuntimeError: put here by the test" in error
    assert "Traceback" not in error
    (kept,) = tmp_path.glob("ballbalancer-error-*.txt")
    assert "RuntimeError: put here by the test" in kept.read_text()
    monkeypatch.setenv(TRACEBACK_VARIABLE, "1")
    with pytest.raises(RuntimeError, match="put here by the test"):
        main()


def test_numbers_that_pint_would_misread_arerefused() -> None:
    """Tried as a new user would: ``eccentricity = "0,5 mm"`` ran as 0 m (a balanced
    rotor), ``--set rotor.mass="2,5"`` as 25 kg, ``"2 3"`` and ``"2=3"`` as 6: pint reads a
    decimal comma, a second number or a stray sign its own way.  One number and its units
    only; numbers inside units stay (m^2, N/m^1.5, 1/s, g0)."""
    from ballbalancer.case import to_si

    for text in ("0,5 mm", "2,5", "2 3", "2=3", "2 kg @ 3", "5 g, 3", "=2", "2!", "5 g/2"):
        with pytest.raises(ValueError, match="not part of a number|more than one number"):
            to_si(text, dimension="mass", section=None, key="k")
    assert to_si("2e-3 kg*m^2", dimension="inertia", section=None, key="k") == 2e-3
    assert to_si("1e9 N/m^1.5", dimension="contact_stiffness", section=None, key="k") == 1e9
    assert to_si("9.81 m/s**2", dimension="acceleration", section=None, key="k") == 9.81
    assert to_si("1 g0", dimension="acceleration", section=None, key="k") == 9.80665
    assert to_si("2e-3 kg·m²", dimension="inertia", section=None, key="k") == 2e-3
    assert to_si("1 N·m·s", dimension="torsional_damping", section=None, key="k") == 1.0
    refused(["check", REFERENCE, "--set", "rotor.mass=2,5"], "rotor", "'2,5'")


def test_basins_refuses_a_case_it_cannot_estimate_before_writing(tmp_path) -> None:
    """``basins --grid`` on a motor-driven case left a store behind before refusing."""
    motor = str(Path(REFERENCE).parent / "motor-run-up.toml")
    store = tmp_path / "b.zarr"
    args = ["basins", motor, "--samples", "2", "--grid", "operation.speed=50,60"]
    refused([*args, "--out", str(store)], "constant imposed speed")
    assert not store.exists()
    refused(["basins", REFERENCE, "--grid", "operation.speed=50,60", "--out", str(store),
              "--json"], "--json")  # fmt: skip


def test_shooting_on_a_non_finite_residual_is_a_failure_not_bad_input() -> None:
    """``steady`` of a two-plane rotor under transverse gravity ended in exit status 2 with
    "SVD did not converge" (LAPACK's complaint on stdout): a shooting start whose flow went
    non-finite reached the least-squares solve.  Now that start simply fails."""
    import numpy as np

    from ballbalancer.transient._orbit import chord_newton

    def evaluate(x, fresh):
        return np.array([np.nan, 1.0]), None

    with pytest.raises(FloatingPointError, match="not finite"):
        chord_newton(np.zeros(2), evaluate, lambda x, d: np.eye(2), np.linalg.solve, 1e-10, 5)


def test_a_report_of_a_motor_case_and_of_the_rotor_alone(tmp_path) -> None:
    """``report`` of the shipped motor-run-up example stopped on the basins section (no
    estimate for a motor-driven case), and of a case with no balls on the run-up figure's
    legend of no balls; the sections now say so."""
    motor = str(Path(REFERENCE).parent / "motor-run-up.toml")
    for name, args, words in (
        ("motor.html", [motor, "--sections", "basins"], "No estimate for this case"),
        (
            "alone.html",
            [REFERENCE, "--set", "balancer.balls=0", "--sections", "run-up"],
            "no balls",
        ),
    ):
        page = tmp_path / name
        result = CliRunner().invoke(app, ["report", *args, "-o", str(page)])
        assert result.exit_code == 0, result.output
        assert words in page.read_text()


def test_a_cycle_search_that_searches_nothing_is_not_successful() -> None:
    """``cycles --ways nearby --nearby ''`` said "successful" having run nothing, and so did
    ``cycles_at`` with starts = -1, window = nan or a share of 5: settings now checked."""
    from ballbalancer import reference_case
    from ballbalancer.transient import cycles_at

    refused(["cycles", REFERENCE, "--ways", "nearby", "--nearby", ""], "--nearby", "share")
    case = reference_case()
    for settings, name in (
        ({"starts": -1}, "starts"),
        ({"window": math.nan}, "window"),
        ({"window": 2.0}, "window"),
        ({"nearby": (5.0,)}, "nearby"),
        ({"points": 0}, "points"),
    ):
        with pytest.raises(ValueError, match=f"cycles {name} = "):
            cycles_at(case, **settings)
    washer = str(Path(REFERENCE).parent / "washer-ten-balls.toml")
    packed = ["--set", "balancer.ball_radius=0.0834", "--ways", "transients", "--json"]
    result = CliRunner().invoke(app, ["cycles", washer, *packed])
    assert json.loads(result.stdout)["status"] == "partial"  # ten balls that do not lie apart
    assert "no lattice start places the touching balls apart" in result.stdout
