"""More bad input of a trial of careless command lines (``test_cli_refusals.py`` has the
first): each is refused before any work, with exit status 2 and a message naming the
option as typed, the value and what is allowed; a case that has no equilibria says so as
``equilibria`` does, with exit status 1."""

from __future__ import annotations

from typer.testing import CliRunner

from ballbalancer.cli import app
from helpers import REFERENCE, refused

SPEED_RANGE = ["--param", "operation.speed", "--from", "200", "--to", "300"]
#: The reference rotor, horizontal: transverse gravity makes it time-periodic.
HORIZONTAL = [
    "--set",
    "environment.gravity=9.81",
    "--set",
    'environment.gravity_direction="transverse"',
]
#: The reference case's 2 J_T, the largest J_p a rigid body with its J_T can have.
TWICE_J_T = "must be <= 2 * inertia_transverse = 0.004 kg m^2"


def _words(text: str) -> str:
    """``text`` with every run of white space one space (rich folds long lines)."""
    return " ".join(text.split())


def test_a_range_whose_ends_break_a_constraint_between_parameters_is_refused(
    tmp_path, no_work
) -> None:
    """``continue --second rotor.inertia_polar=1e-3:1e-2`` ran past J_p ≤ 2 J_T and said
    "successful"; ``--param rotor.inertia_transverse`` stopped naming inertia_polar at an
    inner value of its seeding grid.  Each range is now checked at its ends (the corners
    of both ranges for --second), named as typed."""
    second = ["continue", REFERENCE, *SPEED_RANGE, "--second", "rotor.inertia_polar=1e-3:1e-2"]
    refused(
        second,
        "--second 'rotor.inertia_polar=1e-3:1e-2' with --from '200' --to '300'",
        "rotor.inertia_polar = 0.01",
        TWICE_J_T,
    )
    transverse = ["--param", "rotor.inertia_transverse", "--from", "1e-3", "--to", "1e-2"]
    message = refused(
        ["continue", REFERENCE, *transverse],
        "--from '1e-3' --to '1e-2'",
        "at rotor.inertia_transverse = 0.001",
        "must be <= 2 * inertia_transverse = 0.002 kg m^2",
    )
    assert "0.0048" not in message  # no value of the seeding grid
    polar = ["--param", "rotor.inertia_polar", "--from", "1e-3", "--to", "1e-2"]
    refused(["continue", REFERENCE, *polar], "--from '1e-3'", "= 0.01 (SI)", TWICE_J_T)
    grid = ["--grid", "rotor.inertia_polar=1e-3:1e-2:5", "--out", str(tmp_path / "s.zarr")]
    refused(["sweep", REFERENCE, *grid], "grid 'rotor.inertia_polar=1e-3:1e-2:5'", TWICE_J_T)
    refused(  # (the end typed, not the first inner value that breaks it, 0.0055)
        ["sweep", REFERENCE, *grid], "at rotor.inertia_polar = 0.01 (SI)"
    )
    design = ["--vary", "rotor.inertia_polar=1e-3:1e-2", "--band", "200:300"]
    refused(["design", REFERENCE, *design], "--vary rotor.inertia_polar = 0.01", TWICE_J_T)


def test_the_speed_the_band_sets_is_not_a_design_variable(no_work) -> None:
    """``design --vary operation.speed=...`` ran, each design's speed overwritten by the
    band's."""
    args = ["design", REFERENCE, "--vary", "operation.speed=100:200", "--band", "200:300"]
    refused(args, "--vary operation.speed = 100.0:200.0", "(--band)", "cannot be varied")


def test_a_time_periodic_case_has_no_response_nor_sweep_of_equilibria(tmp_path) -> None:
    """``response`` and ``sweep`` of the horizontal rotor said "successful" over no states;
    now they end as ``equilibria`` does: status time_periodic, its message, exit status 1,
    and nothing written."""
    from ballbalancer import reference_case
    from ballbalancer.analysis import find_equilibria

    horizontal = {"environment.gravity": 9.81, "environment.gravity_direction": '"transverse"'}
    expected = find_equilibria(reference_case().with_overrides(horizontal)).message
    assert "ballbalancer.transient.steady_states" in expected
    runner = CliRunner()
    found = runner.invoke(app, ["equilibria", REFERENCE, *HORIZONTAL])
    assert found.exit_code == 1 and f"status: time_periodic — {expected}" in _words(found.output)
    table = tmp_path / "r.csv"
    response = ["response", REFERENCE, *HORIZONTAL, "--from", "100", "--to", "300"]
    curve = runner.invoke(app, [*response, "--csv", str(table)])
    assert curve.exit_code == 1, curve.output
    assert f"status: time_periodic — {expected}" in _words(curve.output)
    assert "successful" not in curve.output and not table.exists()
    store = tmp_path / "s.zarr"
    grid = ["--grid", "operation.speed=100,200", "--out", str(store), "--workers", "0"]
    swept = runner.invoke(app, ["sweep", REFERENCE, *HORIZONTAL, *grid])
    assert swept.exit_code == 1, swept.output
    assert f"status: time_periodic — {expected}" in _words(swept.output)
    assert "successful" not in swept.output and not store.exists()


def test_the_cost_of_steady_is_bounded(no_work) -> None:
    """``steady --starts 10000 --relax 100000`` was accepted: 10⁹ forcing periods, a day of
    integration."""
    for args, words in (
        (["--starts", "10000"], ("--starts 10000", "from 0 to 1000")),
        (["--relax", "100000"], ("--relax 100000", "from 1 to 10000")),
        (["--relax", "0"], ("--relax 0", "from 1 to 10000")),
        (
            ["--starts", "1000", "--relax", "10000"],
            ("--starts × --relax = 1000 × 10000", "at most 1000000"),
        ),
    ):
        refused(["steady", REFERENCE, *args], *words)


def test_messages_name_the_options_as_typed(tmp_path, no_work) -> None:
    """Before: "samples = 0", "continuation points = 0", "workers must be …",
    "chunk_points must be …", "range [100.0, 100.0]", and every key of the registry listed
    as a choice of ``--second``."""
    store = ["--grid", "operation.speed=100,200", "--out", str(tmp_path / "s.zarr")]
    for args, words in (
        (["simulate", REFERENCE, "--t-end", "1", "--samples", "0"], ("--samples 0", "2 to")),
        (["continue", REFERENCE, *SPEED_RANGE, "--points", "0"], ("--points 0", "from 10")),
        (["sweep", REFERENCE, *store, "--workers", "-1"], ("--workers -1", ">= 0")),
        (["sweep", REFERENCE, *store, "--chunk-points", "0"], ("--chunk-points 0", ">= 1")),
        (
            ["continue", REFERENCE, "--param", "operation.speed", "--from", "100", "--to", "100"],
            ("--from '100' --to '100'", "must differ", "100.0"),
        ),
    ):
        message = refused(args, *words)
        assert "samples =" not in message and "continuation" not in message
    message = refused(["continue", REFERENCE, *SPEED_RANGE, "--second", "foo=1:2"], "'foo'")
    listed = message.partition("one of ")[2]
    assert "balancer.tilt" in listed and "operation.speed" in listed
    assert "balancer.balls" not in listed and "rotor.unbalance," not in listed
    message = refused(
        ["continue", REFERENCE, *SPEED_RANGE, "--second", "balancer.balls=1:3"],
        "balancer.balls cannot be continued",
    )
    assert "balancer.balls" not in message.partition("continuous parameters: ")[2]


def test_an_existing_store_names_the_resume_option(tmp_path) -> None:
    """The message said "--resume (resume=True)", the library's words beside the CLI's."""
    store = tmp_path / "s.zarr"
    store.mkdir()
    args = ["sweep", REFERENCE, "--grid", "operation.speed=100,200", "--out", str(store)]
    message = refused([*args, "--workers", "0"], "already exists", "pass --resume")
    assert "resume=True" not in message


def test_the_exaggeration_of_the_3d_view_is_bounded(tmp_path, no_work) -> None:
    """``report --exaggerate 1e300`` overflowed in the 3D view and wrote the report."""
    page = tmp_path / "r.html"
    for option in ("--exaggerate", "--exaggerate-tilt"):
        refused(["report", REFERENCE, "-o", str(page), option, "1e300"], f"{option} 1e+300")
        refused(["report", REFERENCE, "-o", str(page), option, "1e7"], "<= 1e+06")
    assert not page.exists()


def test_the_rotor_alone_has_no_balancer_parameter_to_vary(tmp_path, no_work) -> None:
    """With ``balancer.balls = 0``, ``--param balancer.tilt`` was refused but ``--second``
    and ``sweep --grid`` of it ran; all three are now refused the same way."""
    alone = ["--set", "balancer.balls=0"]
    words = "the case has no balls (balancer.balls = 0"
    tilt = ["--param", "balancer.tilt", "--from", "0", "--to", "0.1"]
    refused(["continue", REFERENCE, *alone, *tilt], "--param balancer.tilt", words)
    second = [*SPEED_RANGE, "--second", "balancer.tilt=0:0.1"]
    refused(["continue", REFERENCE, *alone, *second], "--second 'balancer.tilt=0:0.1'", words)
    grid = ["--grid", "balancer.tilt=0:0.1:3", "--out", str(tmp_path / "s.zarr")]
    refused(["sweep", REFERENCE, *alone, *grid], "grid 'balancer.tilt=0:0.1:3'", words)


def test_a_section_that_is_not_a_table_is_reported_first(tmp_path) -> None:
    """``rotor = 5`` with no [support] reported the missing section first."""
    case = tmp_path / "case.toml"
    case.write_text('rotor = 5\n\n[operation]\nspeed = "3000 rpm"\n')
    message = refused(["check", str(case)], "[rotor] = 5: must be a table", "write [rotor]")
    assert "missing" not in message
