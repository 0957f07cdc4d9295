"""What every command shares: the case argument and ``--set``, loading a case or failing
cleanly, consoles, the first-use notice, and the parameter tables.

Every bad input ends in :func:`fail`: ``error: <message>`` on stderr and exit status
:data:`EXIT_INVALID`, never a traceback.
"""

from __future__ import annotations

import tempfile
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, NoReturn

import typer
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from ..case import (
    FRAME_EXPLANATION,
    SPEED_UNITS,
    Case,
    CaseError,
    flatten,
    format_speed,
    parameter,
)

__all__ = [
    "EXIT_INTERRUPTED",
    "EXIT_INVALID",
    "OUTPUT_SUFFIXES",
    "CaseArgument",
    "SPEED_UNITS",
    "SetOption",
    "SpeedUnitsOption",
    "check_output_folder",
    "check_outputs",
    "derived_table",
    "fail",
    "first_use",
    "format_value",
    "frame_note",
    "load_case_or_exit",
    "parameter_table",
    "parse_set_options",
    "show_speed",
    "speed_units",
    "step_bar",
    "wide_console",
]

#: Exit code for an invalid or unreadable case (the same code click uses for usage errors).
EXIT_INVALID = 2
#: Exit code after Ctrl-C (128 + SIGINT, as shells report it).
EXIT_INTERRUPTED = 130

CaseArgument = Annotated[
    Path, typer.Argument(metavar="CASE", help="TOML case file.", show_default=False)
]
SetOption = Annotated[
    list[str] | None,
    typer.Option(
        "--set",
        metavar="SECTION.KEY=VALUE",
        help="Override a case parameter, e.g. --set balancer.tilt='2 deg'. Repeatable.",
        show_default=False,
    ),
]


SpeedUnitsOption = Annotated[
    str | None,
    typer.Option(
        "--units",
        help="Unit of the speeds shown: rpm, rad/s or Hz (rev/s). Default: rpm if the case "
        "file gives operation.speed in rpm, else rad/s. JSON stays SI and names the unit.",
        show_default=False,
    ),
]


def speed_units(choice: str | None, case_path: Path | str) -> str:
    """The unit speeds are shown in: ``choice``, or the case file's (rpm when its
    operation.speed is written in rpm), or rad/s; exit 2 for an unknown one."""
    if choice is not None:
        if choice not in SPEED_UNITS:
            fail(f"--units {choice!r}: must be one of {', '.join(SPEED_UNITS)}")
        return choice
    from ..case import read_toml

    try:
        speed = read_toml(case_path).get("operation", {}).get("speed")
    except (OSError, CaseError, AttributeError):
        return "rad/s"
    return "rpm" if isinstance(speed, str) and "rpm" in speed else "rad/s"


def show_speed(value: float, units: str, digits: int = 10) -> str:
    """A speed (rad/s) in ``units``, with the unit: ``"2866.4 rpm"``."""
    return format_speed(value, units, digits)


def fail(message: str) -> NoReturn:
    """Print ``error: message`` on stderr and exit with :data:`EXIT_INVALID`."""
    # Plain echo rather than rich: messages must not be re-wrapped or styled on stderr.
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code=EXIT_INVALID)


#: The names each kind of output file takes: its format is fixed by the command (a figure's
#: by the suffix), so the name must say it.
OUTPUT_SUFFIXES: dict[str, tuple[str, ...]] = {
    "figure": (".png", ".svg", ".pdf"),
    "NetCDF": (".nc",),
    "HTML": (".html", ".htm"),
    "CSV": (".csv",),
    "Zarr": (".zarr",),
}


def _writable_folder(folder: Path, option: str, path: Path) -> None:
    """Exit 2 unless a file can be created in the existing ``folder`` (tried with a
    temporary file, removed at once)."""
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        fail(f"{option} {path}: cannot write in the folder {folder} ({exc.strerror or exc})")


def _named(path: Path, option: str, kind: str) -> Path:
    """The folder ``path`` goes in, after exit 2 unless it names a file or store of
    ``kind`` in an existing folder."""
    if path.name in ("", ".", ".."):
        fail(f"{option} {str(path)!r}: give the name of the {kind} file to write")
    folder = path.parent
    if folder.exists() and not folder.is_dir():
        fail(f"{option} {path}: {folder} is a file, not a folder")
    if not folder.is_dir():
        fail(f"{option} {path}: the folder {folder} does not exist; create it first")
    return folder


def _suffix(path: Path, option: str, kind: str) -> None:
    suffixes = OUTPUT_SUFFIXES[kind]
    if path.suffix.lower() not in suffixes:
        fail(f"{option} {path}: a {kind} file's name ends in {' or '.join(suffixes)}")


def _check_output(path: Path, option: str, kind: str) -> None:
    """Exit 2 unless ``path`` can be written as ``kind`` (a key of :data:`OUTPUT_SUFFIXES`):
    its name ends in one of the kind's suffixes, its folder exists and takes files, and
    nothing of the other sort has its name (a folder, for a file; a file, for a Zarr store,
    which is a folder: an existing store is the sweep's to resume or refuse).  An existing
    file is overwritten.  Nothing is written."""
    if kind == "Zarr" and path.exists() and not path.is_dir():
        fail(f"{option} {path}: is a file, not a Zarr store; give another path")
    if kind != "Zarr" and path.is_dir():
        fail(f"{option} {path}: is a folder; give the path of a file to write")
    folder = _named(path, option, kind)
    _suffix(path, option, kind)
    _writable_folder(folder, option, path)


def check_outputs(case: Path | None, *outputs: tuple[str, Path | None, str]) -> None:
    """Before any work: each output (option, path, kind; path None: not asked for) can be
    written as its kind (:data:`OUTPUT_SUFFIXES`), none of them is the case file ``case``,
    and no two are one path."""
    source = None if case is None else case.resolve()
    seen: dict[Path, str] = {}
    for option, path, kind in outputs:
        if path is None:
            continue
        where = path.resolve()
        if where == source:
            fail(f"{option} {path}: is the case file; give another path to write")
        if where in seen:
            fail(f"{option} {path}: is also the {seen[where]} path; give each output its own")
        seen[where] = option
        _check_output(path, option, kind)


def check_output_folder(path: Path, option: str) -> None:
    """Before any work: exit 2 unless ``path`` is a folder that takes files, or can be
    created as one (its nearest existing parent takes files).  Nothing is written."""
    if not str(path).strip() or path.name in ("", "."):
        fail(
            f"{option} {str(path)!r}: give the name of the folder to write into (this "
            "one: its full path)"
        )
    if path.exists() and not path.is_dir():
        fail(f"{option} {path}: is a file, not a folder; give a folder to write into")
    existing = path
    while not existing.exists():
        existing = existing.parent
    if not existing.is_dir():
        fail(f"{option} {path}: {existing} is a file, so the folder cannot be created")
    _writable_folder(existing, option, path)


def parse_set_options(items: Sequence[str]) -> dict[str, str]:
    """Turn ``["section.key=value", ...]`` into ``{"section.key": "value"}`` (later wins)."""
    overrides: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            fail(f"--set {item!r}: expected SECTION.KEY=VALUE, e.g. --set balancer.tilt='2 deg'")
        overrides[key.strip()] = value.strip()
    return overrides


def load_case_or_exit(
    path: Path | str, overrides: Sequence[str] | Mapping[str, str] | None = None
) -> Case:
    """Load and validate a case with its ``--set`` overrides (given as ``"section.key=value"``
    items or an already parsed mapping), or :func:`fail` naming the problem."""
    if overrides is None:
        parsed: Mapping[str, str] = {}
    elif isinstance(overrides, Mapping):
        parsed = overrides
    else:
        parsed = parse_set_options(overrides)
    if Path(path).is_dir():
        fail(f"case file {str(path)!r}: is a folder; give the path of a TOML case file")
    try:
        case = Case.from_toml(path)
    except CaseError as exc:
        message = str(exc)
        fail(message if message.startswith(str(path)) else f"{message} (in {path})")
    except FileNotFoundError:
        fail(f"case file not found: {path}")
    except OSError as exc:
        fail(f"cannot read case file {path}: {exc.strerror or exc}")
    try:
        return case.with_overrides(parsed) if parsed else case
    except CaseError as exc:
        fail(f"--set: {exc}")


def wide_console() -> Console:
    """A stdout console; piped output (no terminal width) gets 150 columns, so that rich
    does not fold wide tables at 80."""
    console = Console()
    return console if console.is_terminal else Console(width=150)


def step_bar(label: str) -> Progress:
    """A progress bar on stderr for work in named steps: ``<label>: <step> ━━━━ 0:00:03``."""
    return Progress(
        TextColumn(f"{label}: {{task.description}}"),
        BarColumn(),
        TimeElapsedColumn(),
        console=Console(stderr=True),
    )


@contextmanager
def first_use(case: Case, task: str) -> Iterator[None]:
    """Around work that may compile on first use: a status line on stderr saying what takes
    seconds (a spinner on a terminal, one plain line otherwise), nothing when all is ready."""
    from ..compiled import first_use_notice

    notice = first_use_notice(case.layout, task)
    if notice is None:
        yield
        return
    console = Console(stderr=True)
    if not console.is_terminal:
        typer.echo(f"note: {notice}", err=True)
        yield
        return
    with console.status(notice):
        yield


def format_value(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.10g}"
    return str(value)


def parameter_table(case: Case) -> Table:
    """Every parameter of ``case`` in SI, with its unit, from the registry."""
    table = Table(title="Case parameters (SI)")
    table.add_column("section")
    table.add_column("key")
    table.add_column("value", justify="right")
    table.add_column("unit")
    for key, value in flatten(case).items():
        section, _, name = key.rpartition(".")
        table.add_row(section, name, format_value(value), parameter(key).unit)
    return table


def derived_table(case: Case) -> Table:
    omega_c = case.critical_speed
    table = Table(title="Derived")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    stiffness = "Σ k_b" if case.bearings else "k"
    mass = "m + n m_b" if len(case.planes) <= 1 else "m + Σ n_j m_bj"
    table.add_row(f"total mass M = {mass}", format_value(case.total_mass), "kg")
    rpm = SPEED_UNITS["rpm"]
    label = f"omega_c = sqrt({stiffness}/M), mass M with the balls (the paper's speed scale)"
    table.add_row(label, format_value(omega_c), "rad/s")
    table.add_row(label, format_value(omega_c * rpm), "rpm")
    ratio = format_value(case.operation.speed / omega_c)
    table.add_row(f"speed ratio omega / sqrt({stiffness}/M)", ratio, "")
    layout = case.layout
    kind = "time-periodic in the rotating frame" if layout.periodic else "autonomous"
    table.add_row("model layout", f"{layout.key} ({kind})", "")
    return table


def model_words(case: Case) -> str:
    """The model in a title: ``n = 2, torsional damping frame: rotating`` for the paper's
    layouts, ``layout n2x2-brg2 (balls per plane 2, 2)`` otherwise."""
    layout = case.layout
    if layout.is_single:
        return f"n = {case.n_balls}, torsional damping frame: {layout.torsional_damping_frame}"
    planes = ", ".join(str(n) for n in layout.planes) or "none"
    return f"layout {layout.key} (balls per plane {planes})"


def per_plane(case: Case, values: Sequence[float], fmt: str) -> str:
    """Ball values formatted with ``fmt``, planes separated by `` | ``."""
    parts = case.layout.split(values)
    return " | ".join(", ".join(format(float(v), fmt) for v in part) for part in parts)


def frame_note(case: Case) -> str:
    """What the case's torsional damping frame means, and the alternative (with bearings:
    that their dampers act on absolute velocities)."""
    frame = case.layout.torsional_damping_frame
    if frame is None:
        return (
            "Bearings: each damper acts on the absolute velocity of its bearing point, so no "
            "damping frame applies (the centroid supports' torsional_damping_frame is not used)."
        )
    return f"{FRAME_EXPLANATION} This case: {frame!r}."
