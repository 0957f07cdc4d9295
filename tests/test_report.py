"""The HTML report in headless Chromium, offline, and the matplotlib figures."""

import io
import shutil
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure
from tests.helpers import labels_have_units, not_blank, render_png

from ballbalancer import (
    continuation,
    find_equilibria,
    reference_case,
    response_curve,
    simulate,
    stability_map,
)
from ballbalancer.plot import (
    characteristic_geometry,
    plot_ball_positions,
    plot_bifurcation,
    plot_orbit,
    plot_response,
    plot_stability_map,
    plot_time_history,
)
from ballbalancer.report import build_report

CASE = reference_case()
OUTPUT = Path(__file__).resolve().parent.parent / "test-output"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="module")
def results():
    omega_c = CASE.critical_speed
    return {
        "equilibria": find_equilibria(CASE),
        "curve": response_curve(CASE, np.linspace(0.5, 4, 30) * omega_c),
        "branches": continuation(CASE, "operation.speed", 0.5 * omega_c, 4 * omega_c),
        "run": simulate(CASE, 5.0, samples=501),
        "map": stability_map(
            CASE,
            ("operation.speed", np.linspace(0.8, 3, 8) * omega_c),
            ("balancer.tilt", np.radians(np.linspace(0, 5, 5))),
        ),
    }


def test_matplotlib_figures_are_drawn_with_units(results) -> None:
    figures = [
        plot_response(results["curve"]),
        plot_bifurcation(results["branches"]),
        plot_stability_map(results["map"]),
        plot_time_history(results["run"]),
        plot_orbit(results["run"]),
        plot_ball_positions(results["equilibria"].stable[0]),
    ]
    OUTPUT.mkdir(exist_ok=True)
    for k, fig in enumerate(figures):
        png = render_png(fig)
        assert not_blank(png), k
        labels_have_units(fig)
        buffer = io.StringIO()
        fig.savefig(buffer, format="svg")
        assert buffer.getvalue().count("<path") > 10
        (OUTPUT / f"figure-{k}.png").write_bytes(png)
    # drawing on a given axes returns that axes' figure
    host = Figure()
    ax = host.add_subplot()
    assert plot_response(results["curve"], ax=ax) is host


def test_geometry_of_the_3d_view_is_the_characteristic(results) -> None:
    """The drawn perpendiculars really meet the drawn track axis (d_i = 0)."""
    stable = results["equilibria"].stable[0]
    geometry = characteristic_geometry(CASE, stable.coordinates)
    assert np.all(geometry["distances"] < 1e-12)
    # away from equilibrium they miss it
    moved = stable.coordinates.copy()
    moved[5] += 0.3
    assert characteristic_geometry(CASE, moved)["distances"][0] > 1e-6


def test_the_3d_view_fits_its_frame_and_exaggerates_the_tilt(results, tmp_path) -> None:
    """Issue 14: the scene's axis ranges hold every point drawn, with a margin, and the
    figure resizes with its page; ``tilt_exaggerate`` draws the tilt k times larger while
    the legend gives d_i of the true state; the report's stylesheet sizes only its own
    figures' SVGs (not plotly's nested layers, which it used to squash)."""
    from ballbalancer.plot import plot_characteristic_3d
    from ballbalancer.report import ReportOptions

    stable = results["equilibria"].stable[0]
    for tilt in (1.0, 50.0):
        fig = plot_characteristic_3d(
            CASE, stable.coordinates, exaggerate=200.0, tilt_exaggerate=tilt
        )
        for name in "xyz":
            low, high = getattr(fig.layout.scene, f"{name}axis").range
            for trace in fig.data:
                values = np.asarray(getattr(trace, name), dtype=float).ravel()
                values = values[np.isfinite(values)]
                assert low < values.min() and values.max() < high, (name, trace.name)
        assert fig.layout.autosize
        labels = [t.name for t in fig.data if t.name.startswith("perpendicular")]
        assert labels and all("d = " in label for label in labels)
        assert all(float(label.split("d = ")[1].split(" m")[0]) < 1e-11 for label in labels)
    rim = next(t for t in fig.data if t.name == "rotor rim")
    drawn = np.ptp(np.asarray(rim.z, dtype=float)) / 1e3  # the rim's axial extent, m
    radius = 1.15 * CASE.balancer.track_radius
    tilt = float(np.arccos(np.cos(stable.coordinates[3]) * np.cos(stable.coordinates[4])))
    assert drawn == pytest.approx(2 * radius * np.sin(50 * tilt), rel=2e-2)
    with pytest.raises(ValueError, match="tilt_exaggerate"):
        ReportOptions(tilt_exaggerate=0.0)
    page = build_report(CASE, tmp_path / "3d.html", options=ReportOptions(sections=("3d",)))
    text = page.read_text()
    assert ".figure>svg{" in text and ".figure svg{" not in text


@pytest.mark.skipif(
    CHROMIUM is None, reason="Debian's chromium is not installed (.ci/run installs it)"
)
def test_report_renders_offline_in_headless_chromium(tmp_path) -> None:
    from playwright.sync_api import sync_playwright

    path = build_report(CASE, tmp_path / "report.html")
    console, failed, requested = [], [], []
    with sync_playwright() as pw:
        browser = pw.chromium.launch(
            executable_path=CHROMIUM,
            args=[
                "--no-sandbox",
                "--disable-gpu",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--no-first-run",
            ],
        )
        context = browser.new_context(offline=True, viewport={"width": 1200, "height": 900})
        page = context.new_page()
        page.on("console", lambda m: console.append(m) if m.type == "error" else None)
        page.on("pageerror", lambda e: console.append(e))
        page.on("requestfailed", lambda r: failed.append(r.url))
        page.on("request", lambda r: requested.append(r.url))
        page.goto(path.as_uri())
        page.wait_for_selector("#view3d .gl-container canvas", timeout=30000)
        page.wait_for_timeout(1500)
        OUTPUT.mkdir(exist_ok=True)
        page.screenshot(path=str(OUTPUT / "report.png"), full_page=True)
        shots = {}
        for name in (
            "fig-response",
            "fig-bifurcation",
            "fig-campbell",
            "fig-transient",
            "fig-orbit",
            "fig-cycles",
            "fig-floquet",
            "fig-basins",
            "fig-balls",
            "fig-3d",
        ):
            element = page.locator(f"#{name}")
            element.scroll_into_view_if_needed()
            shots[name] = element.screenshot()
            (OUTPUT / f"report-{name}.png").write_bytes(shots[name])
        equations = page.locator(".eq svg").count()
        browser.close()
    assert not console, [str(c) for c in console]
    assert not failed, failed
    assert all(url.startswith("file://") for url in requested), requested
    assert equations == 5 + CASE.n_balls
    for name, png in shots.items():
        assert not_blank(png), name


def test_report_options_pick_the_range_the_run_up_and_the_sections(tmp_path) -> None:
    """``report --from --to --ramp --duration --sections``: only the sections asked for are
    on the page; the run-up is sampled at 24 points a revolution or more (an orbit is drawn
    as a curve, not a polygon); a section that does not exist is refused with exit 2."""
    from typer.testing import CliRunner

    from ballbalancer.cli import app
    from ballbalancer.report import ReportOptions, run_up_transient
    from ballbalancer.transient import SpeedProfile

    options = ReportOptions(run_up=SpeedProfile.ramp(50.0, 300.0, 5.0), duration=10.0)
    run = run_up_transient(CASE, options)
    per_turn = 2 * np.pi / np.max(np.diff(run.times) * run.omega[1:])  # samples a revolution
    assert per_turn >= 24, per_turn
    path = tmp_path / "part.html"
    args = ["report", "examples/reference.toml", "-o", str(path)]
    done = CliRunner().invoke(
        app,
        [
            *args,
            "--from",
            "100",
            "--to",
            "400",
            "--ramp",
            "50:300:5",
            "--duration",
            "10",
            "--sections",
            "equilibria,run-up",
            "--exaggerate",
            "20",
            "--units",
            "rpm",
        ],
    )
    assert done.exit_code == 0, done.output
    page = path.read_text()
    assert 'id="fig-transient"' in page and 'id="fig-balls"' in page
    assert 'id="fig-campbell"' not in page and 'id="fig-3d"' not in page
    assert "Equations" not in page and "477.465 rpm" in page  # the ramp asked for: 50 rad/s
    assert "rad/s" not in page.split("Run-up transient")[1].split("</p>")[0]
    refused = CliRunner().invoke(app, [*args, "--sections", "equilibria,poetry"])
    assert refused.exit_code == 2 and "--sections" in refused.stderr
    refused = CliRunner().invoke(app, [*args, "--units", "furlong"])
    assert refused.exit_code == 2 and "--units 'furlong'" in refused.stderr
    refused = CliRunner().invoke(app, [*args, "--exaggerate-tilt", "0"])
    assert refused.exit_code == 2 and "--exaggerate-tilt 0.0: must be > 0" in refused.stderr
