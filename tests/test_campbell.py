"""The Campbell diagram (issue 14): natural frequencies in the fixed frame against speed.

Checked against the closed forms of the rigid rotor on isotropic centroid supports, without
damping (Genta, Dynamics of Rotating Systems, 2005, §4.4): cylindrical whirl at √(k/m),
forward and backward, at every speed; conical whirl split by the gyroscopic moment,
f = (±J_p Ω + √(J_p² Ω² + 4 J_T k_T)) / (2 J_T); forward modes meeting 1X at √(k/m) and
√(k_T/(J_T − J_p)).  The reference rotor has J_p = 2 J_T, where the spinning frame's conical
eigenvalue is double: the split into pure whirls is checked there too.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ballbalancer import reference_case
from ballbalancer.analysis import KINDS, campbell

#: No damping, and G on the shaft axis: the closed forms hold exactly (an eccentricity of
#: 0.5 mm couples tilt and translation, moving the conical frequencies by 2e-6)
UNDAMPED = {"support.damping": 0.0, "support.torsional_damping": 0.0, "rotor.eccentricity": 0.0}


def _mode(diagram, row: int, kind: str, whirl: int) -> np.ndarray:
    """The frequency of the one mode of ``kind`` and ``whirl`` at ``row`` (fails unless
    there is exactly one: an empty selection would pass any comparison)."""
    chosen = (diagram.kind[row] == KINDS.index(kind)) & (diagram.whirl[row] == whirl)
    assert np.count_nonzero(chosen) == 1, (row, kind, whirl)
    return diagram.frequency[row][chosen]


@pytest.mark.parametrize("polar", [0.001, 0.004])  # J_p < J_T, and the disc J_p = 2 J_T
def test_rotor_alone_matches_the_closed_forms(polar: float) -> None:
    case = reference_case().with_overrides({**UNDAMPED, "rotor.inertia_polar": polar})
    speeds = np.linspace(50.0, 1500.0, 30)
    diagram = campbell(case, speeds)
    assert diagram.status.name == "successful"
    m, k = case.rotor.mass, case.support.radial_stiffness
    transverse, k_t = case.rotor.inertia_transverse, case.support.torsional_stiffness
    for row, omega in enumerate(speeds):
        for whirl in (1, -1):
            np.testing.assert_allclose(
                _mode(diagram, row, "cylindrical", whirl), math.sqrt(k / m), rtol=1e-6
            )
        root = math.sqrt((polar * omega) ** 2 + 4 * transverse * k_t)
        forward = (polar * omega + root) / (2 * transverse)
        backward = (-polar * omega + root) / (2 * transverse)
        np.testing.assert_allclose(_mode(diagram, row, "conical", 1), forward, rtol=1e-9)
        np.testing.assert_allclose(_mode(diagram, row, "conical", -1), backward, rtol=1e-9)
    np.testing.assert_allclose(diagram.damping[np.isfinite(diagram.damping)], 0.0, atol=1e-9)
    critical = {kind: speed for speed, kind, sense in diagram.critical_speeds if sense == "forward"}
    assert critical["cylindrical"] == pytest.approx(math.sqrt(k / m), rel=1e-6)
    if polar < transverse:  # the forward conical mode meets 1X
        assert critical["conical"] == pytest.approx(math.sqrt(k_t / (transverse - polar)), rel=1e-3)
    else:
        assert "conical" not in critical


def test_modes_are_tracked_through_1x_and_each_critical_speed_is_listed_once() -> None:
    """Each mode of the rotor alone keeps its number over the whole range — through its 1X
    crossing, where the spinning-frame eigenvalue's Im λ changes sign — with one kind and
    one whirl; the four rotor modes meet 1X once each (√(k/m) forward and backward, the
    conical pair at their closed-form crossings), no more."""
    polar = 0.001
    case = reference_case().with_overrides({**UNDAMPED, "rotor.inertia_polar": polar})
    diagram = campbell(case, np.linspace(50.0, 1500.0, 60))
    assert np.all(np.isfinite(diagram.track))
    tracks = np.unique(diagram.track)
    assert len(tracks) == diagram.frequency.shape[1] == 5
    for t in tracks:
        chosen = diagram.track == t
        assert np.count_nonzero(chosen) == len(diagram.speeds)  # once per speed
        assert len(np.unique(diagram.kind[chosen])) == 1
        assert len(np.unique(diagram.whirl[chosen])) == 1
    found = sorted((kind, sense) for _, kind, sense in diagram.critical_speeds)
    assert found == [
        ("conical", "backward"),
        ("conical", "forward"),
        ("cylindrical", "backward"),
        ("cylindrical", "forward"),
    ]
    m, k = case.rotor.mass, case.support.radial_stiffness
    transverse, k_t = case.rotor.inertia_transverse, case.support.torsional_stiffness
    conical = {s: v for v, kind, s in diagram.critical_speeds if kind == "conical"}
    # (J_T ∓ J_p) Ω² = k_T: the forward and backward conical frequency equals Ω
    assert conical["forward"] == pytest.approx(math.sqrt(k_t / (transverse - polar)), rel=1e-3)
    assert conical["backward"] == pytest.approx(math.sqrt(k_t / (transverse + polar)), rel=1e-3)
    for speed, kind, _ in diagram.critical_speeds:
        if kind == "cylindrical":
            assert speed == pytest.approx(math.sqrt(k / m), rel=1e-6)


def test_a_mode_that_changes_kind_is_one_mode_and_makes_no_crossing() -> None:
    """The optical drive's balanced state has a forward mode, half rotor and half balls, at
    222–231 rad/s while the speed goes 236–252 rad/s: its balls' share passes 0.5, so its
    kind changes between ``ball`` and ``cylindrical``.  It stays one tracked mode, and it
    never meets 1X: no cylindrical forward critical speed in this range (a detector on the
    lowest cylindrical forward frequency saw one at the kind change, 238.7 rad/s)."""
    from pathlib import Path

    from ballbalancer.case import load_case

    path = Path(__file__).parents[1] / "examples" / "optical-drive.toml"
    diagram = campbell(load_case(path), np.linspace(230.0, 252.0, 23), state="balanced")
    assert diagram.status.name == "successful"
    forward_below = (diagram.whirl > 0) & (diagram.frequency < diagram.speeds[:, None] - 5.0)
    mixed = [
        t
        for t in np.unique(diagram.track[forward_below])
        if {KINDS.index("ball"), KINDS.index("cylindrical")}
        <= set(diagram.kind[diagram.track == t].tolist())
    ]
    assert len(mixed) == 1
    chosen = diagram.track == mixed[0]
    assert np.count_nonzero(chosen) == len(diagram.speeds)
    assert np.all(diagram.frequency[chosen] < diagram.speeds - 5.0)
    assert not [c for c in diagram.critical_speeds if c[1:] == ("cylindrical", "forward")]


def test_the_followed_balanced_state_is_the_searched_one() -> None:
    """About the balanced state the diagram follows one state by Newton from speed to
    speed: its modes equal those about the state that a fresh search finds at each speed
    (one speed per call), to 1e-9, on the reference rotor from 0.5 to 15 ω_c."""
    case = reference_case()
    speeds = np.linspace(50.0, 1500.0, 12)
    followed = campbell(case, speeds, state="balanced")
    assert followed.status.name == "successful"
    for i, speed in enumerate(speeds):
        searched = campbell(case, [speed], state="balanced")
        n = searched.frequency.shape[1]
        assert np.all(np.isnan(followed.frequency[i, n:]))  # (the widest speed's columns)
        np.testing.assert_allclose(followed.frequency[i, :n], searched.frequency[0], rtol=1e-9)
        np.testing.assert_allclose(
            followed.damping[i, :n], searched.damping[0], rtol=1e-7, atol=1e-12
        )


def test_at_rest_the_frequencies_are_the_static_ones() -> None:
    """At rest (Ω = 1e-6 rad/s, the least speed a case takes, where the gyroscopic split of
    the conical pair is 2e-9 of it) the rotor alone has √(k/m) (twice: x and y), √(k_T/J_T)
    (twice) and the axial √(k/m) (the paper's supports: k along x, y and z), to 1e-8."""
    case = reference_case().with_overrides(UNDAMPED)
    diagram = campbell(case, [1e-6])
    found = np.sort(diagram.frequency[0][np.isfinite(diagram.frequency[0])])
    m, k = case.rotor.mass, case.support.radial_stiffness
    k_t, transverse = case.support.torsional_stiffness, case.rotor.inertia_transverse
    expected = np.sort([math.sqrt(k / m)] * 3 + [math.sqrt(k_t / transverse)] * 2)
    np.testing.assert_allclose(found, expected, rtol=1e-8)


def test_damping_ratios_and_the_balanced_state() -> None:
    """With the reference's damping the cylindrical ratio is c/(2√(k m)) = 0.1 at every
    speed; about the balanced state the balls add modes of their own."""
    case = reference_case()
    rotor = campbell(case, [150.0, 300.0])
    expected = case.support.damping / (
        2 * math.sqrt(case.support.radial_stiffness * case.rotor.mass)
    )
    chosen = rotor.kind == KINDS.index("cylindrical")
    assert np.count_nonzero(chosen) == 4  # forward and backward at both speeds
    np.testing.assert_allclose(rotor.damping[chosen], expected, rtol=1e-6)
    balanced = campbell(case, [150.0, 300.0], state="balanced")
    assert balanced.status.name == "successful"
    assert np.any(balanced.kind == KINDS.index("ball"))
    data = balanced.to_dict()
    assert data["state"] == "balanced" and len(data["modes"]) == balanced.frequency.shape[1]
    assert set(balanced.to_xarray().data_vars) >= {"frequency", "whirl", "damping_ratio"}


def test_the_damping_ratios_are_drawn_under_the_diagram() -> None:
    """``plot_damping_ratios`` draws every mode's ζ at every speed (the diagram's own
    values, nothing else), with units on its axes; ``campbell --plot`` and the report put it
    under the frequencies."""
    from ballbalancer.plot import plot_damping_ratios
    from helpers import labels_have_units

    diagram = campbell(reference_case(), np.linspace(50.0, 1500.0, 12))
    figure = plot_damping_ratios(diagram)
    ax = figure.axes[0]
    marks = [line for line in ax.lines if line.get_label() in ("forward", "backward", "axial")]
    drawn = np.sort(np.concatenate([np.asarray(line.get_ydata(), float) for line in marks]))
    np.testing.assert_allclose(drawn, np.sort(diagram.damping[np.isfinite(diagram.damping)]))
    assert np.any(np.isclose(drawn, 0.1, rtol=1e-6))  # c / (2 sqrt(k m)), the cylindrical modes
    labels_have_units(figure)


def test_cli_campbell_writes_json_netcdf_and_a_plot(tmp_path) -> None:
    """``campbell --json --out --plot``: both states, SI in the JSON with the display unit,
    a NetCDF over (state, speed, mode), a PNG; a bad --state is refused with exit 2."""
    import json

    import xarray as xr
    from typer.testing import CliRunner

    from ballbalancer.cli import app

    runner = CliRunner()
    out, plot = tmp_path / "campbell.nc", tmp_path / "campbell.png"
    args = ["campbell", "examples/reference.toml", "--from", "500 rpm", "--to", "3000 rpm"]
    result = runner.invoke(
        app, [*args, "--points", "6", "--json", "--out", str(out), "--plot", str(plot)]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["display_units"] == "rad/s" and len(data["speeds"]) == 6
    rotor, balanced = data["rotor_alone"], data["balanced"]
    for block in (rotor, balanced):
        assert len(block["frequencies"]) == 6
        for frequencies, whirl in zip(block["frequencies"], block["whirl"], strict=True):
            assert frequencies == sorted(frequencies) and len(whirl) == len(frequencies)
            assert set(whirl) <= {"forward", "backward", "axial"}
    forward = [c for c in data["critical_speeds"] if c["whirl"] == "forward"]
    first = min(forward, key=lambda c: c["speed"] if c["state"] == "rotor" else math.inf)
    assert first["mode"] == "cylindrical" and first["state"] == "rotor"
    assert first["speed"] == pytest.approx(99.5, rel=1e-3)  # damped √(k/m)
    stored = xr.open_dataset(out, engine="scipy")
    assert stored.frequency.dims == ("state", "operation_speed", "mode")
    assert plot.stat().st_size > 10_000
    refused = runner.invoke(app, [*args, "--state", "spinning"])
    assert refused.exit_code == 2 and "--state" in refused.output


def test_mode_shapes_of_the_rotor_alone() -> None:
    """Mode shapes (``mode_shapes``) at 200 rad/s of the reference rotor alone on its
    centre supports: the frequencies are the Campbell diagram's at that speed; the
    cylindrical modes translate without tilting (the shaft's whirl the same at every z),
    the conical modes tilt about C without translating (a node at z = 0); the figure has
    units on its axes."""
    from ballbalancer.analysis import KINDS, campbell, mode_shapes
    from helpers import labels_have_units, not_blank, render_png

    case = reference_case()
    shapes = mode_shapes(case, 200.0)
    assert shapes is not None
    row = campbell(case, [200.0])
    np.testing.assert_allclose(shapes.frequency, row.frequency[0], rtol=1e-12)
    z = np.linspace(-0.1, 0.1, 5)
    for k in range(len(shapes)):
        kind, shape = KINDS[int(shapes.kind[k])], shapes.shapes[k]
        profile = shapes.whirl_radius(k, z)
        if kind == "cylindrical":
            assert np.abs(shape[3:5]).max() < 1e-9 * np.abs(shape[:2]).max()
            np.testing.assert_allclose(profile, profile[0], rtol=1e-9)
        elif kind == "conical":
            assert np.abs(shape[:2]).max() < 1e-9 * np.abs(shape[3:5]).max()
            assert profile[2] < 1e-9 * profile.max()
            np.testing.assert_allclose(profile[0], profile[-1], rtol=1e-9)
    assert {"cylindrical", "conical"} <= {KINDS[int(k)] for k in shapes.kind}
    fig = shapes.plot()
    labels_have_units(fig)
    assert not_blank(render_png(fig))


def test_campbell_modes_option(tmp_path) -> None:
    """``campbell --modes SPEED``: the JSON gains ``modes`` per state (the cylindrical modes
    of the rotor alone are pure translation, the conical pure tilt); ``--modes-plot``
    writes the figure; ``--modes-plot`` without ``--modes`` is refused with exit 2."""
    import json

    from typer.testing import CliRunner

    from ballbalancer.cli import app

    runner = CliRunner()
    plot = tmp_path / "modes.png"
    args = ["campbell", "examples/reference.toml", "--from", "50", "--to", "300"]
    result = runner.invoke(
        app, [*args, "--points", "4", "--modes", "200", "--modes-plot", str(plot), "--json"]
    )
    assert result.exit_code == 0, result.output
    modes = json.loads(result.output)["modes"]
    assert set(modes) == {"rotor", "balanced"}
    for row in modes["rotor"]:
        if row["kind"] == "cylindrical":
            assert row["translation_share"] == pytest.approx(1.0, abs=1e-9)
        elif row["kind"] == "conical":
            assert row["translation_share"] == pytest.approx(0.0, abs=1e-9)
    assert plot.stat().st_size > 10_000
    refused = runner.invoke(app, [*args, "--modes-plot", str(tmp_path / "x.png")])
    assert refused.exit_code == 2 and "give --modes" in refused.output
    assert not (tmp_path / "x.png").exists()
