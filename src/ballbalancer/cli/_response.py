"""``ballbalancer response``: steady whirl against speed, with and without the balancer."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.markup import escape
from rich.table import Table

from ..case import CaseError
from ._common import (
    SPEED_UNITS,
    CaseArgument,
    SetOption,
    SpeedUnitsOption,
    check_outputs,
    fail,
    first_use,
    load_case_or_exit,
    show_speed,
    speed_units,
    wide_console,
)
from ._values import parse_positive, parse_speed_grid

__all__ = ["response_command"]


def response_command(
    case: CaseArgument,
    start: Annotated[str, typer.Option("--from", help="Lowest speed (SI or with units).")],
    stop: Annotated[str, typer.Option("--to", help="Highest speed (SI or with units).")],
    points: Annotated[int, typer.Option("--points", help="Speeds in the range.")] = 60,
    balanced_below: Annotated[
        str | None,
        typer.Option(
            "--balanced-below",
            help="Call a speed balanced where the least whirl of a stable state is below "
            "this length, e.g. '1 um' (default: 5 % of the eccentricity at every station).",
        ),
    ] = None,
    overrides: SetOption = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the JSON (SI).")] = False,
    csv_path: Annotated[
        Path | None, typer.Option("--csv", help="Write every speed as CSV.")
    ] = None,
    out: Annotated[Path | None, typer.Option("--out", help="Write the curve as NetCDF.")] = None,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Write the figure (PNG, SVG or PDF).")
    ] = None,
    units: SpeedUnitsOption = None,
) -> None:
    """Steady response against speed: the least whirl of a stable state with the balancer,
    the rotor alone, and their ratio (the suppression), with where the rotor is balanced.
    A time-periodic case has no equilibria: its status, as `equilibria` gives it, and exit
    status 1."""
    from ..analysis import response_curve

    loaded = load_case_or_exit(case, overrides)
    shown = speed_units(units, case)
    if not 2 <= points <= 100_000:
        fail(f"--points {points}: must be a whole number from 2 to 100000")
    check_outputs(
        case, ("--csv", csv_path, "CSV"), ("--out", out, "NetCDF"), ("--plot", plot, "figure")
    )
    try:
        speeds = parse_speed_grid(start, stop, points)
        limit = None
        if balanced_below is not None:
            limit = parse_positive(balanced_below, "length", "--balanced-below")
        with first_use(loaded, "equilibria"):
            curve = response_curve(loaded, speeds)
    except (CaseError, ValueError) as exc:
        fail(str(exc))
    if "status" in curve.attrs:  # a time-periodic case: no equilibria, as `equilibria` says
        status, message = curve.attrs["status"], curve.attrs["message"]
        if as_json:
            typer.echo(json.dumps({"points": [], "status": status, "message": message}))
        else:
            wide_console().print(f"status: {status} — {message}", highlight=False)
        raise typer.Exit(code=1)
    if limit is None:
        balanced = curve.balanced_stable_exists.values > 0
        rule = "a stable state within 5 % of ε at every balance station"
    else:
        balanced = curve.best_whirl.values <= limit
        rule = f"a stable state whirling below {limit:g} m"
    curve["balanced"] = ("operation_speed", balanced.astype(float), {"rule": rule})
    rows = _rows(curve, balanced)
    if out is not None:
        try:
            curve.to_netcdf(out, engine="scipy")
        except (OSError, ValueError) as exc:
            fail(f"--out {out}: writing failed ({exc})")
    if csv_path is not None:
        _write_csv(csv_path, rows, shown)
    if plot is not None:
        from ..plot import plot_response

        plot_response(curve, scale=1 / SPEED_UNITS[shown], unit=shown).savefig(plot)
    if as_json:
        typer.echo(json.dumps({"points": rows, "balanced_rule": rule, "display_units": shown}))
        return
    _print(rows, shown, rule)


def _rows(curve, balanced: np.ndarray) -> list[dict[str, float | bool | None]]:
    def value(name: str, k: int) -> float | None:
        v = float(curve[name].values[k])
        return v if math.isfinite(v) else None

    return [
        {
            "speed": float(speed),
            "whirl_without_balancer": value("whirl_without_balancer", k),
            "best_whirl": value("best_whirl", k),
            "best_tilt": value("best_tilt", k),
            "suppression": value("suppression", k),
            "balanced": bool(balanced[k]),
        }
        for k, speed in enumerate(curve["operation_speed"].values)
    ]


def _write_csv(path: Path, rows: list[dict[str, float | bool | None]], shown: str) -> None:
    try:
        with path.open("w", newline="", encoding="utf-8") as handle:
            writer = csv.writer(handle)
            writer.writerow(
                [
                    "speed_rad_per_s",
                    f"speed_{shown.replace('/', '_per_')}",
                    "whirl_without_balancer_m",
                    "best_whirl_m",
                    "best_tilt_rad",
                    "suppression",
                    "balanced",
                ]
            )
            for r in rows:
                speed = float(r["speed"] or 0.0)
                writer.writerow(
                    [
                        speed,
                        speed * SPEED_UNITS[shown],
                        r["whirl_without_balancer"],
                        r["best_whirl"],
                        r["best_tilt"],
                        r["suppression"],
                        int(bool(r["balanced"])),
                    ]
                )
    except OSError as exc:
        fail(f"--csv {path}: writing failed ({exc.strerror or exc})")


def _print(rows: list[dict[str, float | bool | None]], shown: str, rule: str) -> None:
    table = Table(title=escape("Steady response: least whirl of a stable state [µm]"))
    for name in (f"speed [{shown}]", "rotor alone", "with balancer", "suppression", "balanced"):
        table.add_column(escape(name))
    picks = np.unique(np.linspace(0, len(rows) - 1, min(len(rows), 16)).round().astype(int))

    def micro(v: float | bool | None) -> str:
        return "—" if v is None else f"{float(v) * 1e6:.4g}"

    for k in picks:
        r = rows[k]
        ratio = r["suppression"]
        table.add_row(
            show_speed(float(r["speed"] or 0.0), shown, 6),
            micro(r["whirl_without_balancer"]),
            micro(r["best_whirl"]),
            "—" if ratio is None else f"{float(ratio):.3g}",
            "yes" if r["balanced"] else "no",
        )
    console = wide_console()
    console.print(table)
    speeds = [float(r["speed"] or 0.0) for r in rows if r["balanced"]]
    if speeds:
        console.print(
            f"balanced ({rule}) at {len(speeds)} of {len(rows)} speeds, from "
            f"{show_speed(min(speeds), shown, 6)} to {show_speed(max(speeds), shown, 6)}",
            highlight=False,
        )
    else:
        console.print(f"balanced ({rule}) at none of the {len(rows)} speeds", highlight=False)
