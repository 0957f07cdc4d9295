"""Jupyter views (issue 14): ``_repr_html_`` of Case, EquilibriumSet, Trajectory and
BranchSet — a table with the result's own numbers, every text escaped."""

from __future__ import annotations

import dataclasses

from ballbalancer import find_equilibria, reference_case, simulate
from ballbalancer.analysis import continuation


def test_case_and_equilibria_show_their_numbers() -> None:
    case = reference_case()
    page = case._repr_html_()
    assert "<table" in page and "rotor.mass" in page and "kg" in page
    found = find_equilibria(case)
    page = found._repr_html_()
    assert f"{len(found)} equilibria ({len(found.stable)} stable)" in page
    stable = found.stable[0]
    assert f"{stable.whirl_radius * 1e6:.4g}" in page
    marked = dataclasses.replace(found, message="a < b & c")
    assert "a &lt; b &amp; c" in marked._repr_html_()


def test_run_and_branches_show_their_verdicts() -> None:
    case = reference_case()
    run = simulate(case, 2.0, samples=21)
    page = run._repr_html_()
    assert "successful" in page and "outcome" in page and "final whirl of C" in page
    branches = continuation(case, "operation.speed", 90.0, 110.0)
    page = branches._repr_html_()
    assert "hopf at operation.speed = 99.8951" in page and "<table" in page


def test_campbell_and_cycle_branches_show_their_tables() -> None:
    from ballbalancer.analysis import campbell
    from ballbalancer.transient import hopf_cycle_branch

    case = reference_case()
    diagram = campbell(case, [50.0, 150.0])
    page = diagram._repr_html_()
    assert "Campbell diagram about the rotor" in page
    assert "critical speed (cylindrical, forward whirl)" in page
    hopf = next(b for b in continuation(case, "operation.speed", 90.0, 110.0).bifurcations)
    branch = hopf_cycle_branch(case, "operation.speed", hopf, points=2, first=4e-3)
    page = branch._repr_html_()
    assert "2 cycles" in page and f"{branch.periods[0]:.8g}" in page
