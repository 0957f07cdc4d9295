"""Bad input on every command, as a careless new user gives it (a trial of ~150 command
lines): each is refused before any work with exit status 2, a message naming the option,
the value and what is allowed, and no traceback; numerical failures are statuses; an
unexpected error is said to be a bug in one line.  The work is replaced by a function that
fails the test if it is called, where the refusal must come first."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from ballbalancer.cli import app

REFERENCE = str(Path(__file__).resolve().parent.parent / "examples" / "reference.toml")
SPEED_RANGE = ["--param", "operation.speed", "--from", "200", "--to", "300"]


def _never(*_args, **_kwargs):
    raise AssertionError("the work started before the input was checked")


@pytest.fixture
def no_work(monkeypatch):
    import ballbalancer.analysis
    import ballbalancer.report
    import ballbalancer.sweep
    import ballbalancer.transient

    for module, name in (
        (ballbalancer.transient, "simulate"),
        (ballbalancer.transient, "basin_estimate"),
        (ballbalancer.transient, "cycles_at"),
        (ballbalancer.transient, "steady_states"),
        (ballbalancer.analysis, "continuation"),
        (ballbalancer.analysis, "design"),
        (ballbalancer.analysis, "design_cost"),
        (ballbalancer.analysis, "campbell_diagram"),
        (ballbalancer.analysis, "response_curve"),
        (ballbalancer.report, "build_report"),
        (ballbalancer.sweep, "run_sweep"),
    ):
        if hasattr(module, name):
            monkeypatch.setattr(module, name, _never)


def _refused(args: list[str], *words: str) -> str:
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, (args, result.output)
    assert "Traceback" not in result.output
    for word in words:
        assert word in result.stderr, (args, result.stderr)
    return result.stderr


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
        _refused(args, option, suffix)
    csv = tmp_path / "r.csv"
    response = ["response", REFERENCE, "--from", "100", "--to", "300"]
    _refused([*response, "--plot", figure, "--csv", str(csv)], "--plot")
    assert not csv.exists() and list(tmp_path.iterdir()) == []


def test_an_output_is_never_the_case_file_nor_another_output(tmp_path, no_work) -> None:
    case = tmp_path / "case.toml"
    case.write_text(Path(REFERENCE).read_text())
    before = case.read_text()
    _refused(["simulate", str(case), "--t-end", "1", "--out", str(case)], "is the case file")
    twice = str(tmp_path / "a.png")
    args = ["campbell", str(case), "--from", "100", "--to", "300", "--modes", "200"]
    args += ["--plot", twice, "--modes-plot", twice]
    _refused(args, "--modes-plot", "is also the --plot path")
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
        _refused(["sweep", REFERENCE, *grid, "--out", str(target)], "--out", words)
        _refused(["basins", REFERENCE, *grid, "--out", str(target)], "--out", words)
    assert not (tmp_path / "missing").exists()
    _refused(["sweep", REFERENCE, *grid, "--out", ""], "--out", "give the name")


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
        message = _refused(args, *words)
        assert "(or 0)" not in message and "pip install" not in message


def test_a_start_beyond_the_blow_up_bounds_is_bad_input() -> None:
    """A tilt of 2 rad started the run, which then stopped as blown up (exit status 1):
    the start is refused as input."""
    args = ["simulate", REFERENCE, "--t-end", "1", "--initial", "gamma1=2"]
    _refused(args, "initial gamma1 = 2.0", "1.5708 rad")


def test_basin_starts_beyond_the_blow_up_bounds_are_bad_input() -> None:
    """``--rotor-spread 1e9`` drew starts 500 km off the axis, and every run "did not
    settle"."""
    args = ["basins", REFERENCE, "--samples", "2", "--rotor-spread", "1e9"]
    _refused(args, "--rotor-spread = 1000000000.0", "blown up")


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
        _refused(["design", REFERENCE, *mass, *extra, *band], *words)


def test_a_resume_from_a_junk_file_says_what_it_is(tmp_path) -> None:
    junk = tmp_path / "junk.nc"
    junk.write_text("junk")
    args = ["simulate", REFERENCE, "--t-end", "1", "--resume", "--out", str(junk)]
    message = _refused(args, "not a run written by simulate --out")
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
