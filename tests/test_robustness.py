"""Values that `check` used to accept and the solvers then crashed on (issue 15, item 3):
every quantity of the registry refuses magnitudes outside its dimension's physically
meaningful span (``MAGNITUDES``) with exit 2, naming the field; integers too large for a
float are refused the same way; and values inside the bounds give a result or a status,
never an exception (hypothesis)."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from ballbalancer import find_equilibria, reference_case
from ballbalancer.case import PARAMETERS, CaseError, flatten
from ballbalancer.case._units import MAGNITUDES
from ballbalancer.cli import app

REFERENCE = str(Path(__file__).resolve().parent.parent / "examples" / "reference.toml")
# Keys that only some layouts take (bearings, drive, gravity): their own tests cover them.
_PLAIN = [
    key
    for key, entry in PARAMETERS.items()
    if entry.kind == "quantity"
    and key.split(".")[0] in ("rotor", "support", "balancer", "operation")
    and key.count(".") == 1
]


@pytest.mark.parametrize("key", _PLAIN)
def test_huge_and_tiny_magnitudes_are_refused_by_name(key: str) -> None:
    entry = PARAMETERS[key]
    tiny, huge = MAGNITUDES[entry.dimension]
    runner = CliRunner()
    values = [10 * huge]
    if tiny > 0 and entry.bounds.contains(tiny / 10):
        values.append(tiny / 10)
    for value in values:
        if not entry.bounds.contains(value):
            continue  # its own bounds refuse it already (tested elsewhere)
        result = runner.invoke(app, ["check", REFERENCE, "--set", f"{key}={value!r}"])
        assert result.exit_code == 2, (key, value, result.output)
        assert f"[{entry.section}] {entry.name}" in result.stderr
        assert "magnitude" in result.stderr and "Traceback" not in result.output


@pytest.mark.parametrize("key", ["rotor.mass", "balancer.balls", "operation.speed"])
def test_integers_too_large_for_a_float_are_refused(key: str) -> None:
    result = CliRunner().invoke(app, ["check", REFERENCE, "--set", f"{key}={'9' * 400}"])
    assert result.exit_code == 2 and key.split(".")[1] in result.stderr
    assert "Traceback" not in result.output


def test_the_span_of_the_reference_case_is_inside_the_magnitudes() -> None:
    """Every value of the reference case lies inside its dimension's span (the spans leave
    decades on either side of real rotors)."""
    values = flatten(reference_case())
    for key in _PLAIN:
        value = values.get(key)
        if not isinstance(value, float) or value == 0:
            continue
        tiny, huge = MAGNITUDES[PARAMETERS[key].dimension]
        assert tiny * 1e3 <= abs(value) <= huge / 1e3 or PARAMETERS[key].dimension in (
            "angle",
            "ratio",
        ), key


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    mass=st.floats(1e-3, 1e4),
    speed=st.floats(1e-2, 1e4),
    stiffness=st.floats(1.0, 1e12),
    eccentricity=st.floats(0.0, 1e-1),
)
def test_values_inside_the_bounds_give_a_result_or_a_status(
    mass: float, speed: float, stiffness: float, eccentricity: float
) -> None:
    """Over 6 decades of mass, speed and stiffness: find_equilibria returns a status, and a
    successful one only with roots of small residual."""
    try:
        case = reference_case().with_overrides(
            {
                "rotor.mass": mass,
                "operation.speed": speed,
                "support.stiffness": stiffness,
                "rotor.eccentricity": eccentricity,
            }
        )
    except CaseError:
        return  # refused by name: allowed
    found = find_equilibria(case)
    assert found.status.name in ("successful", "partial", "search_failed", "no_equilibrium")
    for e in found:
        assert math.isfinite(e.whirl_radius) and e.residual < 1e-8


def test_a_byte_order_mark_is_accepted(tmp_path) -> None:
    """Editors on Windows write a UTF-8 BOM; it was refused as invalid TOML."""
    marked = tmp_path / "bom.toml"
    marked.write_bytes(b"\xef\xbb\xbf" + Path(REFERENCE).read_bytes())
    result = CliRunner().invoke(app, ["check", str(marked)])
    assert result.exit_code == 0, result.output


def test_case_file_errors_name_the_file_and_set_errors_the_option(tmp_path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(Path(REFERENCE).read_text().replace('mass = "1 kg"', 'mass = "-1 kg"'))
    result = CliRunner().invoke(app, ["check", str(bad)])
    assert result.exit_code == 2 and "[rotor] mass" in result.stderr
    assert str(bad) in result.stderr
    override = CliRunner().invoke(app, ["check", REFERENCE, "--set", "rotor.mass=-1"])
    assert override.exit_code == 2 and override.stderr.startswith("error: --set: [rotor] mass")


def test_an_empty_ramp_is_refused_not_ignored() -> None:
    result = CliRunner().invoke(app, ["simulate", REFERENCE, "--t-end", "1", "--ramp", ""])
    assert result.exit_code == 2 and "--ramp" in result.stderr


def test_a_damaged_numba_cache_is_cleared_and_compiled_again(tmp_path) -> None:
    """Issue 15, item 7: garbage in numba's cache files raised UnpicklingError on every later
    run until the cache was deleted by hand.  Now the run clears it, says so, compiles again
    and succeeds; the run after it is warm (no compile note)."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "BALLBALANCER_CACHE_DIR": str(tmp_path)}
    command = [sys.executable, "-m", "ballbalancer", "equilibria", REFERENCE, "--json"]

    def run() -> subprocess.CompletedProcess[str]:
        return subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)

    assert run().returncode == 0
    damaged = sorted((tmp_path / "numba").rglob("*.nb[ic]"))
    assert damaged
    for path in damaged:
        path.write_bytes(b"garbage")
    recovered = run()
    assert recovered.returncode == 0, recovered.stderr
    assert "Traceback" not in recovered.stderr and "unreadable" in recovered.stderr
    assert '"status": "successful"' in recovered.stdout
    warm = run()
    assert warm.returncode == 0 and "compiling" not in warm.stderr


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("'10**10**10 rpm'", "power of a number"),
        ("'2^100 rpm'", "power of a number"),
        (f"'{'9' * 5000} rpm'", "at most 200"),
    ],
)
def test_values_that_would_hang_the_parser_are_refused(text: str, words: str) -> None:
    """pint evaluates 10**10**10 exactly and parses megabytes of digits for minutes; both
    hung `check`.  The message shortens the value it echoes."""
    started = time.perf_counter()
    result = CliRunner().invoke(app, ["check", REFERENCE, "--set", f"operation.speed={text}"])
    assert time.perf_counter() - started < 5
    assert result.exit_code == 2 and words in result.stderr and "[operation] speed" in result.stderr
    assert len(result.stderr) < 600


def test_an_integer_beyond_pythons_digit_limit_in_a_file_is_refused(tmp_path) -> None:
    huge = tmp_path / "huge.toml"
    text = Path(REFERENCE).read_text()
    huge.write_text(text.replace('speed = "297.0442628930023 rad/s"', "speed = " + "9" * 5000))
    result = CliRunner().invoke(app, ["check", str(huge)])
    assert result.exit_code == 2 and "invalid TOML" in result.stderr
    assert "Traceback" not in result.output


def test_a_bare_word_is_not_read_as_a_value() -> None:
    """`--ramp a:b:c` said "'a' has dimension [time]" (pint's annum); a value needs a number."""
    result = CliRunner().invoke(app, ["simulate", REFERENCE, "--t-end", "1", "--ramp", "a:b:c"])
    assert result.exit_code == 2 and "--ramp FROM" in result.stderr
    assert "no number" in result.stderr and "[time]" not in result.stderr


def test_a_newton_end_that_is_no_root_is_rejected() -> None:
    """Found by the hypothesis test above: 6391 kg at 1 rad/s on supports of 3.6e11 N/m.
    Newton stopped on its step at a point of scaled residual 1.6e-6 next to the true root;
    it is rejected, and the status says the search was partial."""
    case = reference_case().with_overrides(
        {
            "rotor.mass": 6391.25,
            "operation.speed": 1.0,
            "support.stiffness": 364112948898.75,
            "rotor.eccentricity": 0.0625,
        }
    )
    found = find_equilibria(case)
    assert found.equilibria and all(e.residual < 1e-8 for e in found)
    assert found.status.name == "partial" and "rejected" in found.message
