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
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path
from typing import Any

import numpy as np
import sympy as sp
from matplotlib.figure import Figure

from .. import __version__
from ..analysis import (
    BranchSet,
    CampbellDiagram,
    Equilibrium,
    EquilibriumSet,
    campbell,
    continuation,
    find_equilibria,
    response_curve,
)
from ..case import SPEED_UNITS, Case, Layout, flatten, format_speed, parameter
from ..model import appendix_13, symbols_for
from ..plot import (
    MAX_EXAGGERATION,
    plot_ball_positions,
    plot_bifurcation,
    plot_characteristic_3d,
    plot_damping_ratios,
    plot_orbit,
    plot_response,
    plot_time_history,
)
from ..transient import MAX_T_END, IntegratorOptions, SpeedProfile, Trajectory, simulate
from ._periodic import basins_section, cycles_section, outcome_section

__all__ = [
    "REPORT_SECTIONS",
    "REPORT_STEPS",
    "ReportOptions",
    "build_report",
    "equilibria_table",
    "run_up_transient",
]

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
.figure{margin:1em 0}.figure>svg{max-width:100%;height:auto}.note{color:#555;font-size:.9em}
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


def _critical_words(diagrams: list[CampbellDiagram], units: str) -> str:
    words = []
    for d in diagrams:
        state = "rotor alone" if d.state == "rotor" else "balanced state"
        found = ", ".join(
            f"{kind} {sense} {format_speed(speed, units, 5)}"
            for speed, kind, sense in d.critical_speeds
        )
        words.append(f"{state}: {found or 'none in this range'}")
    return "; ".join(words)


def _campbell_figure(diagrams: list[CampbellDiagram], units: str) -> Figure:
    figure = Figure(figsize=(12.8, 7.6), layout="constrained")
    n, scale = len(diagrams), 1 / SPEED_UNITS[units]
    for k, diagram in enumerate(diagrams):
        diagram.plot(figure.add_subplot(2, n, k + 1), scale, units)
        plot_damping_ratios(diagram, figure.add_subplot(2, n, n + k + 1), scale, units)
    return figure


#: The report's sections, in page order (:class:`ReportOptions` picks some; the case is
#: always there).
REPORT_SECTIONS = (
    "equations",
    "equilibria",
    "response",
    "bifurcation",
    "campbell",
    "run-up",
    "cycles",
    "basins",
    "3d",
)


@dataclass(frozen=True)
class ReportOptions:
    """What the report computes and shows.

    ``speeds``: the (low, high) range of the response curve, the continuation and the
    Campbell diagram, rad/s (default 0.3–5 ω_c); ``run_up``: the speed profile of the run-up
    (default 0.3 ω_c to the case's speed over 10 s, then constant; a motor drives its own),
    over ``duration`` s; ``sections``: some of :data:`REPORT_SECTIONS`; ``exaggerate`` and
    ``tilt_exaggerate``: the 3D view's factors on the whirl and on the tilt (> 0, at most
    :data:`~ballbalancer.plot.MAX_EXAGGERATION`); ``units``: the
    unit of the speeds shown (one of :data:`~ballbalancer.case.SPEED_UNITS`)."""

    speeds: tuple[float, float] | None = None
    run_up: SpeedProfile | None = None
    duration: float = 30.0
    sections: tuple[str, ...] = REPORT_SECTIONS
    exaggerate: float = 1.0
    tilt_exaggerate: float = 1.0
    units: str = "rad/s"

    def __post_init__(self) -> None:
        if self.units not in SPEED_UNITS:
            raise ValueError(
                f"report units {self.units!r}: must be one of {', '.join(SPEED_UNITS)}"
            )
        unknown = [s for s in self.sections if s not in REPORT_SECTIONS]
        if unknown or not self.sections:
            raise ValueError(
                f"report sections {', '.join(unknown) or '(none)'}: must be some of "
                f"{', '.join(REPORT_SECTIONS)}"
            )
        if self.speeds is not None and not 0 < self.speeds[0] < self.speeds[1]:
            raise ValueError(f"report speeds {self.speeds!r}: need 0 < low < high (rad/s)")
        if not (math.isfinite(self.duration) and 0 < self.duration <= MAX_T_END):
            raise ValueError(
                f"report duration {self.duration!r} s: must be > 0 and <= {MAX_T_END:g} s"
            )
        for name in ("exaggerate", "tilt_exaggerate"):
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 < value <= MAX_EXAGGERATION):
                raise ValueError(
                    f"report {name} {value!r}: must be > 0 and <= {MAX_EXAGGERATION:g} (a "
                    "factor; the 3D view overflows beyond)"
                )


def run_up_transient(case: Case, options: ReportOptions) -> Trajectory:
    """The run-up, sampled from the dense output at 24 points a revolution or more (at
    most 200 000 samples)."""
    omega_c = case.critical_speed
    ramp = options.run_up
    if ramp is None and not case.motor:
        ramp = SpeedProfile.ramp(0.3 * omega_c, case.operation.speed, 10.0)
    fastest = max((*(ramp.speeds if ramp else ()), case.operation.speed))
    turns = fastest * options.duration / (2 * math.pi)  # at the fastest speed throughout
    samples = int(min(max(1501, math.ceil(24 * turns) + 1), 200_000))
    return simulate(
        case,
        options.duration,
        profile=ramp,
        samples=samples,
        options=IntegratorOptions(rtol=1e-8),
    )


def build_report(
    case: Case,
    path: str | Path,
    *,
    options: ReportOptions | None = None,
    progress: Callable[[str], None] | None = None,
) -> Path:
    """Compute the sections of ``options`` (default: all) and write the self-contained HTML
    report to ``path``.

    ``progress(step)`` is called before each step of :data:`REPORT_STEPS` that runs.
    """
    chosen = options or ReportOptions()
    wanted = set(chosen.sections)
    units = chosen.units

    def step(name: str) -> None:
        if progress:
            progress(name)

    omega_c = case.critical_speed
    low, high = chosen.speeds or (0.3 * omega_c, 5.0 * omega_c)
    parts: dict[str, str] = {}
    if "equations" in wanted:
        step("equations")
        errata = _markdown_table((files("ballbalancer") / "data" / "errata.md").read_text())
        parts["equations"] = f"<h2>Equations</h2>{_equations_section(case)}<h2>Errata</h2>{errata}"
    step("equilibria")
    found = find_equilibria(case)
    stable = min(found.stable, key=lambda e: e.whirl_radius) if found.stable else None
    if wanted & {"equilibria", "response"}:
        step("response curve")
        curve = response_curve(case, np.linspace(low, high, 160))
        if "equilibria" in wanted:
            parts["equilibria"] = _equilibria_part(case, found, stable, curve)
        if "response" in wanted:
            figure = _svg(plot_response(curve, scale=1 / SPEED_UNITS[units], unit=units))
            parts["response"] = (
                f'<h2>Response versus speed</h2><div class="figure" id="fig-response">'
                f"{figure}</div>"
            )
    if wanted & {"bifurcation", "cycles"}:
        step("continuation")
        branches = continuation(case, "operation.speed", low, high)
        if "bifurcation" in wanted:
            parts["bifurcation"] = _bifurcation_part(branches, omega_c, units)
    if "campbell" in wanted:
        step("Campbell diagram")
        speeds = np.linspace(low, high, 40)
        diagrams = [campbell(case, speeds, state) for state in ("rotor", "balanced")]
        parts["campbell"] = _campbell_part(diagrams, units)
    if "cycles" in wanted:
        step("cycle branches")
        parts["cycles"] = (
            "<h2>Periodic orbits</h2><p>The cycles born at the Hopf points of the "
            "continuation, by collocation, with their Floquet multipliers (stable: all but "
            "the trivial one inside the unit circle).</p>"
            f"{cycles_section(case, branches, _svg, units)}"
        )
    if "run-up" in wanted:
        step("run-up transient")
        parts["run-up"] = _run_up_part(run_up_transient(case, chosen), units)
    if "basins" in wanted:
        step("probability of balancing")
        basins = basins_section(case, _svg, units)
        parts["basins"] = f"<h2>Probability of balancing</h2>{basins}"
    if "3d" in wanted:
        step("3D view")
        shown = stable or (found.equilibria[0] if found.equilibria else None)
        parts["3d"] = _view_part(case, shown, chosen.exaggerate, chosen.tilt_exaggerate)
    step("writing")
    body = "\n".join(parts[name] for name in REPORT_SECTIONS if name in parts)
    page = _page(case, body, units)
    path = Path(path)
    path.write_text(page, encoding="utf-8")
    return path


def _page(case: Case, body: str, units: str) -> str:
    frame = case.layout.torsional_damping_frame
    stiffness = "sqrt(Σk_b/M)" if case.bearings else "sqrt(k/M)"
    return f"""<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">
<title>ballbalancer report</title><style>{_STYLE}</style></head><body>
<h1>Rotor with a skew-mounted automatic ball balancer</h1>
<p class="note">ballbalancer {__version__}; {_frame_words(frame)}; ω_c = {stiffness} =
{format_speed(case.critical_speed, units, 6)}.</p>
<h2>Case</h2>{_case_table(case)}
{body}
</body></html>"""


def _equilibria_part(
    case: Case, found: EquilibriumSet, stable: Equilibrium | None, curve: Any
) -> str:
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
    shown = stable or (found.equilibria[0] if found.equilibria else None)
    balls = _svg(plot_ball_positions(shown)) if shown is not None else ""
    return (
        f"<h2>Equilibria</h2><p>{html.escape(found.message)}. {summary}</p>"
        f'{equilibria_table(found)}<div class="figure" id="fig-balls">{balls}</div>'
    )


def _bifurcation_part(branches: BranchSet, omega_c: float, units: str) -> str:
    items = "".join(
        f"<li>{b.type.replace('_', ' ')} at ω = {format_speed(b.parameter, units, 8)} "
        f"({b.parameter / omega_c:.5g} ω_c), branch {b.branch}</li>"
        for b in branches.bifurcations
    )
    return (
        f"<h2>Bifurcation diagram</h2><p>{html.escape(branches.message)}</p><ul>{items}</ul>"
        f'<div class="figure" id="fig-bifurcation">'
        f"{_svg(plot_bifurcation(branches, scale=1 / SPEED_UNITS[units], unit=units))}</div>"
    )


def _campbell_part(diagrams: list[CampbellDiagram], units: str) -> str:
    return (
        "<h2>Campbell diagram</h2><p>Natural frequencies in the fixed frame against speed, "
        "for the rotor alone and about the balanced state; critical speeds where a rotor "
        f"mode meets 1X: {html.escape(_critical_words(diagrams, units))}.</p>"
        f'<div class="figure" id="fig-campbell">{_svg(_campbell_figure(diagrams, units))}</div>'
    )


def _run_up_part(run: Trajectory, units: str) -> str:
    then = "" if run.driven else ", then constant"
    return (
        f"<h2>Run-up transient</h2><p>{html.escape(run.describe_drive(units))}{then}; "
        f"{html.escape(run.message)}.</p>"
        f'<div class="figure" id="fig-transient">{_svg(plot_time_history(run))}</div>'
        f'<div class="figure" id="fig-orbit">{_svg(plot_orbit(run))}</div>'
        f"{outcome_section(run, _svg)}"
    )


def _view_part(case: Case, shown: Equilibrium | None, exaggerate: float, tilt: float) -> str:
    if shown is None:
        return "<h2>Geometric characteristic (3D)</h2><p>No equilibrium: nothing to show.</p>"
    view = plot_characteristic_3d(
        case, shown.coordinates, exaggerate=exaggerate, tilt_exaggerate=tilt
    )
    view_html = view.to_html(
        full_html=False,
        include_plotlyjs=True,
        div_id="view3d",
        config={"displaylogo": False, "responsive": True},
    )
    scale = "" if exaggerate == 1.0 else f" Whirl drawn {exaggerate:g}× larger."
    scale += "" if tilt == 1.0 else f" Tilt drawn {tilt:g}× larger (d_i as at the true state)."
    return (
        "<h2>Geometric characteristic (3D)</h2><p>At the stable equilibrium: the "
        "perpendicular from each ball to the spin axis meets the track's central axis "
        f"(d_i = 0, Eqs. 28–33). Drag to rotate, scroll to zoom.{scale}</p>"
        f'<div class="figure" id="fig-3d">{view_html}</div>'
    )
