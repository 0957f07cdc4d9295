"""Fixtures shared by the test files."""

from __future__ import annotations

import pytest


def _never(*_args, **_kwargs):
    raise AssertionError("the work started before the input was checked")


@pytest.fixture
def no_work(monkeypatch):
    """Every command's work replaced by a function that fails the test if it is called:
    for refusals that must come before any work."""
    import ballbalancer.analysis
    import ballbalancer.report
    import ballbalancer.sweep
    import ballbalancer.transient

    for module, name in (
        (ballbalancer.transient, "simulate"),
        (ballbalancer.transient, "basin_estimate"),
        (ballbalancer.transient, "cycles_at"),
        (ballbalancer.transient, "steady_states"),
        (ballbalancer.transient, "continue_steady"),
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
