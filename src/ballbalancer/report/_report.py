"""``ballbalancer report``: one self-contained HTML file that works offline.

Everything is inlined — figures as SVG, the 3D view with the plotly.js bundle, styles — and
the page makes no network request.  Sections: the case with units, the equations (the
paper's Appendix 13a–f rendered by matplotlib's mathtext), the errata, every equilibrium
with stability and d_i, the response curve, the bifurcation diagram, the Campbell diagram,
a run-up transient and what it ends on, the cycle branches born at the Hopf points with
their Floquet multipliers, P(balanced) against speed, the ball positions and the 3D view of
the geometric characteristic.
"""

from __future__ import annotations

import html
import io
import math
from collections.abc import Callable
from importlib.resources import files
from pathlib import Path

import numpy as np
import sympy as sp
from matplotlib.figure import Figure

from .. import __version__
from ..analysis import (
    CampbellDiagram,
    Equilibrium,
    EquilibriumSet,
    campbell,
    continuation,
    find_equilibria,
    response_curve,
)
from ..case import Case, Layout, flatten, parameter
from ..model import appendix_13, symbols_for
from ..plot import (
    plot_ball_positions,
    plot_bifurcation,
    plot_characteristic_3d,
    plot_orbit,
    plot_response,
    plot_time_history,
)
from ..transient import IntegratorOptions, SpeedProfile, simulate
from ._periodic import basins_section, cycles_section, outcome_section

__all__ = ["REPORT_STEPS", "build_report", "equilibria_table"]

REPORT_STEPS = (
    "equations",
    "equilibria",
    "response curve",
    "continuation",
    "Campbell diagram",
    "cycle branches",
    "run-up transient",
    "probability of balancing",
    "3D view",
    "writing",
)

_STYLE = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;font-size:.9em;margin:.5em 0}
td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}th{background:#f3f3f3}
td:first-child,th:first-child{text-align:left}.eq{overflow-x:auto;margin:.4em 0}
.figure{margin:1em 0}.figure svg{max-width:100%;height:auto}.note{color:#555;font-size:.9em}
.stable{color:#1f77b4;font-weight:600}.unstable{color:#d62728}.marginal{color:#ff7f0e}
"""


def _svg(fig: Figure) -> str:
    buffer = io.StringIO()
    fig.savefig(buffer, format="svg")
    text = buffer.getvalue()
    return text[text.index("<svg") :]


def _equation_svg(label: str, expression: sp.Expr) -> str:
    latex = sp.latex(sp.Eq(expression, 0), symbol_names={})
    fig = Figure(figsize=(0.1, 0.1))
    fig.text(0, 0, f"({label})  ${latex}$", fontsize=11)
    buffer = io.StringIO()
    fig.savefig(buffer, format="svg", bbox_inches="tight", pad_inches=0.05)
    text = buffer.getvalue()
    return text[text.index("<svg") :]


def _case_table(case: Case) -> str:
    rows = []
    for key, value in flatten(case).items():
        section, _, name = key.rpartition(".")
        shown = f"{value:.6g}" if isinstance(value, float) else html.escape(str(value))
        unit = parameter(key).unit
        rows.append(f"<tr><td>[{section}] {name}</td><td>{shown}</td><td>{unit}</td></tr>")
    return (
        "<table><tr><th>parameter</th><th>value (SI)</th><th>unit</th></tr>"
        + "".join(rows)
        + "</table>"
    )


def _markdown_table(text: str) -> str:
    """The errata file's Markdown table as HTML (its only structure: a heading, a table)."""
    lines = [ln for ln in text.splitlines() if ln.startswith("|")]
    rows = [
        [html.escape(c.strip()).replace("`", "") for c in ln.strip("|").split("|")]
        for ln in lines
        if not set(ln) <= set("|- ")
    ]
    head, body = rows[0], rows[1:]
    out = "<table><tr>" + "".join(f"<th>{c}</th>" for c in head) + "</tr>"
    for row in body:
        out += "<tr>" + "".join(f"<td style='text-align:left'>{c}</td>" for c in row) + "</tr>"
    return out + "</table>"


def _frame_words(frame: str | None) -> str:
    if frame is None:
        return "bearing dampers on the absolute velocities of the bearing points"
    if frame == "rotating":
        return (
            "torsional damping frame: <b>rotating</b> (c_T on the rotating-frame tilt rates, "
            "as the paper)"
        )
    return "torsional damping frame: <b>stationary</b> (dampers fixed to the frame)"


def _equations_section(case: Case) -> str:
    """The paper's Appendix (13a–f) as SVG for the paper's layouts; for any other layout
    what its equations are and where to get them."""
    layout = case.layout
    if not layout.is_single or layout.n_balls == 0:
        return (
            f"<p>This case's layout (<code>{html.escape(layout.key)}</code>: balls per plane "
            f"{list(layout.planes)}, {layout.bearings or 'centroid'} supports) goes beyond the "
            "paper. Its equations of motion are derived by both routes (Newton–Euler in "
            "Kane's form, Euler–Lagrange), which agree at random states to 1e-13, and reduce "
            "exactly to the paper's with every option off; "
            "<code>ballbalancer derive --case FILE</code> writes them.</p>"
        )
    s = symbols_for(case.n_balls)
    labels = ["13a", "13b", "13c", "13d", "13e"] + [
        f"13f, i = {i + 1}" for i in range(case.n_balls)
    ]
    svgs = "".join(
        f"<div class='eq'>{_equation_svg(lab, e)}</div>"
        for lab, e in zip(labels, appendix_13(s), strict=True)
    )
    return (
        "<p>Steady-state equations of the paper's Appendix (13a–f) — proved equal to both "
        "derivations of this package (Newton–Euler, Euler–Lagrange) by exact symbolic "
        f"identity.</p>{svgs}"
    )


def _per_plane(values: np.ndarray, layout: Layout, fmt: Callable[[float], str]) -> str:
    """Values of every ball, planes separated by " | "."""
    return " | ".join(", ".join(fmt(v) for v in part) for part in layout.split(values))


def _chains(e: Equilibrium) -> str:
    """The flag of a contact equilibrium: its touching pairs and the largest normal force."""
    if not e.contacts or e.contact_forces is None:
        return ""
    return f" {len(e.contacts)} touching pairs (max {max(e.contact_forces):.3g} N)"


def equilibria_table(found: EquilibriumSet) -> str:
    """The HTML table of the equilibria of the report (contact equilibria flag their pairs)."""
    rows = []
    layout = found.case.layout
    for k, e in enumerate(found.equilibria, 1):
        label = e.stability.label
        rows.append(
            f"<tr><td>{k}</td><td class='{label}'>{label}</td><td>{e.stability.max_real:.4g}</td>"
            f"<td>{e.whirl_radius * 1e6:.4g}</td><td>{e.tilt * 1e3:.4g}</td>"
            f"<td>{_per_plane(e.beta, layout, lambda b: f'{math.degrees(b):.2f}')}</td>"
            f"<td>{_per_plane(e.d, layout, lambda d: f'{d:.1e}')}</td><td>{e.residual:.1e}</td>"
            f"<td>{'balanced' if e.balanced else ''}"
            f"{' degenerate' if e.degenerate else ''}{_chains(e)}</td></tr>"
        )
    return (
        "<table><tr><th>#</th><th>stability</th><th>max Re λ [1/s]</th><th>whirl [µm]</th>"
        "<th>tilt [mrad]</th><th>β [deg]</th><th>d_i [m]</th><th>residual</th><th>flags</th>"
        "</tr>" + "".join(rows) + "</table>"
    )


def _critical_words(diagrams: list[CampbellDiagram]) -> str:
    words = []
    for d in diagrams:
        state = "rotor alone" if d.state == "rotor" else "balanced state"
        found = ", ".join(
            f"{kind} {sense} {speed:.5g} rad/s" for speed, kind, sense in d.critical_speeds
        )
        words.append(f"{state}: {found or 'none in this range'}")
    return "; ".join(words)


def _campbell_figure(diagrams: list[CampbellDiagram]) -> Figure:
    figure = Figure(figsize=(12.8, 4.2), layout="constrained")
    for k, diagram in enumerate(diagrams):
        diagram.plot(figure.add_subplot(1, len(diagrams), k + 1))
    return figure


def build_report(
    case: Case, path: str | Path, *, progress: Callable[[str], None] | None = None
) -> Path:
    """Compute everything and write the self-contained HTML report to ``path``.

    ``progress(step)`` is called before each step of :data:`REPORT_STEPS`.
    """

    def step(name: str) -> None:
        if progress:
            progress(name)

    frame = case.layout.torsional_damping_frame
    omega_c = case.critical_speed
    step("equations")
    equations = _equations_section(case)
    errata = _markdown_table((files("ballbalancer") / "data" / "errata.md").read_text())

    step("equilibria")
    found = find_equilibria(case)
    stable = min(found.stable, key=lambda e: e.whirl_radius) if found.stable else None

    step("response curve")
    curve = response_curve(case, np.linspace(0.3 * omega_c, 5.0 * omega_c, 160))

    step("continuation")
    branches = continuation(case, "operation.speed", 0.3 * omega_c, 5.0 * omega_c)

    step("Campbell diagram")
    speeds = np.linspace(0.3 * omega_c, 5.0 * omega_c, 40)
    diagrams = [campbell(case, speeds, state) for state in ("rotor", "balanced")]

    step("cycle branches")
    cycles = cycles_section(case, branches, _svg)

    step("run-up transient")
    # a motor drives its own run-up (from drive.start_speed); otherwise a 10 s ramp
    ramp = None if case.motor else SpeedProfile.ramp(0.3 * omega_c, case.operation.speed, 10.0)
    run = simulate(case, 30.0, profile=ramp, samples=1501, options=IntegratorOptions(rtol=1e-8))

    ends = outcome_section(run, _svg)

    step("probability of balancing")
    basins = basins_section(case, _svg)

    step("3D view")
    shown = stable if stable is not None else (found.equilibria[0] if found.equilibria else None)
    if shown is not None:
        view = plot_characteristic_3d(case, shown.coordinates, exaggerate=1.0)
        view_html = view.to_html(
            full_html=False, include_plotlyjs=True, div_id="view3d", config={"displaylogo": False}
        )
        balls = _svg(plot_ball_positions(shown))
    else:
        view_html = "<p>No equilibrium: nothing to show.</p>"
        balls = ""

    step("writing")
    bifurcations = "".join(
        f"<li>{b.type.replace('_', ' ')} at ω = {b.parameter:.8g} rad/s "
        f"({b.parameter / omega_c:.5g} ω_c), branch {b.branch}</li>"
        for b in branches.bifurcations
    )
    without = curve.whirl_without_balancer.sel(
        operation_speed=case.operation.speed, method="nearest"
    ).item()
    summary = (
        f"The stable state whirls at {stable.whirl_radius * 1e6:.4g} µm (tilt "
        f"{stable.tilt * 1e3:.4g} mrad) against {without * 1e6:.4g} µm for the rotor "
        f"alone: {stable.whirl_radius / without:.2e} of it."
        if stable
        else "No stable equilibrium at this speed."
    )
    page = f"""<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">
<title>ballbalancer report</title><style>{_STYLE}</style></head><body>
<h1>Rotor with a skew-mounted automatic ball balancer</h1>
<p class="note">ballbalancer {__version__}; {_frame_words(frame)}; ω_c = {
        "sqrt(Σk_b/M)" if case.bearings else "sqrt(k/M)"
    } = {omega_c:.6g} rad/s.</p>
<h2>Case</h2>{_case_table(case)}
<h2>Equations</h2>{equations}
<h2>Errata</h2>{errata}
<h2>Equilibria</h2><p>{html.escape(found.message)}. {summary}</p>{equilibria_table(found)}
<div class="figure" id="fig-balls">{balls}</div>
<h2>Response versus speed</h2><div class="figure" id="fig-response">{
        _svg(plot_response(curve))
    }</div>
<h2>Bifurcation diagram</h2><p>{html.escape(branches.message)}</p><ul>{bifurcations}</ul>
<div class="figure" id="fig-bifurcation">{_svg(plot_bifurcation(branches))}</div>
<h2>Campbell diagram</h2><p>Natural frequencies in the fixed frame against speed, for the
rotor alone and about the balanced state; critical speeds where a forward mode meets 1X: {
        html.escape(_critical_words(diagrams))
    }.</p><div class="figure" id="fig-campbell">{_svg(_campbell_figure(diagrams))}</div>
<h2>Run-up transient</h2><p>{html.escape(run.describe_drive())}{
        "" if run.driven else ", then constant"
    };
{html.escape(run.message)}.</p>
<div class="figure" id="fig-transient">{_svg(plot_time_history(run))}</div>
<div class="figure" id="fig-orbit">{_svg(plot_orbit(run))}</div>
{ends}
<h2>Periodic orbits</h2><p>The cycles born at the Hopf points of the continuation, by
collocation, with their Floquet multipliers (stable: all but the trivial one inside the unit
circle).</p>{cycles}
<h2>Probability of balancing</h2>{basins}
<h2>Geometric characteristic (3D)</h2><p>At the stable equilibrium: the perpendicular from
each ball to the spin axis meets the track's central axis (d_i = 0, Eqs. 28–33). Drag to
rotate, scroll to zoom.</p><div class="figure" id="fig-3d">{view_html}</div>
</body></html>"""
    path = Path(path)
    path.write_text(page, encoding="utf-8")
    return path
