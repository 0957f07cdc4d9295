"""The fuzz corpus of issue 15, generated from the parameter registry: for every parameter
of the reference case's sections, each bad value the registry says it must refuse —
missing (where required), wrong type, NaN, ±inf, 0 and negatives (where the bounds exclude
them), 1e±300 (outside the physically meaningful magnitudes), a 400-digit integer, the
wrong units and garbage units — with the field its message must name.

``python tests/fuzz/corpus.py`` prints the corpus, one input per line.
"""

from __future__ import annotations

from dataclasses import dataclass

from ballbalancer.case import PARAMETERS, flatten, magnitude_problem, reference_case

#: The sections of the reference case (bearings, drive and environment have cases of
#: their own in the tests of those features).
SECTIONS = ("rotor", "support", "balancer", "operation")
#: A value of the wrong dimension for each dimension.
_WRONG_UNIT = {"mass": "5 m", "length": "5 kg", "angle": "5 kg", "angular_speed": "5 m"}


@dataclass(frozen=True)
class FuzzInput:
    """One bad input: ``name`` (for the test id), ``key`` (``section.key``), ``value`` (as
    given to ``--set``, or None: the key removed from the case file) and the text its error
    must contain."""

    name: str
    key: str
    value: str | None
    names: str


def _bad_numbers(entry) -> list[tuple[str, str]]:
    """(label, text) of numbers that ``entry`` must refuse."""
    out = [("nan", "nan"), ("inf", "inf"), ("-inf", "-inf"), ("huge-int", "9" * 400)]
    for label, value in (("zero", 0.0), ("negative", -1.0), ("1e300", 1e300), ("1e-300", 1e-300)):
        dimension = entry.dimension or ""
        inside = entry.bounds.contains(value) and (
            entry.kind != "quantity" or magnitude_problem(value, dimension) is None
        )
        if not inside:
            out.append((label, repr(value)))
    return out


def corpus() -> list[FuzzInput]:
    """Every bad input of the corpus."""
    present = {k for k in _flat_keys()}
    inputs: list[FuzzInput] = []
    for key, entry in PARAMETERS.items():
        section, _, name = key.partition(".")
        if section not in SECTIONS or "." in name or key not in present:
            continue
        names = f"[{section}] {name}"
        if entry.kind in ("quantity", "count"):
            for label, text in _bad_numbers(entry):
                inputs.append(FuzzInput(f"{key}-{label}", key, text, names))
            inputs.append(FuzzInput(f"{key}-list", key, "[1, 2]", names))
            inputs.append(FuzzInput(f"{key}-bool", key, "true", names))
            inputs.append(FuzzInput(f"{key}-garbage-unit", key, "'5 blorbs'", names))
            wrong = _WRONG_UNIT.get(entry.dimension or "")
            if wrong is not None:
                inputs.append(FuzzInput(f"{key}-wrong-unit", key, repr(wrong), names))
        elif entry.kind == "choice":
            inputs.append(FuzzInput(f"{key}-unknown-word", key, "'sideways'", names))
            inputs.append(FuzzInput(f"{key}-number", key, "3", names))
        if entry.required:
            inputs.append(FuzzInput(f"{key}-missing", key, None, names))
    return inputs


def _flat_keys() -> set[str]:
    return set(flatten(reference_case()))


#: Bad command-line options: (arguments after the case file, the text the error names).
OPTION_INPUTS: tuple[tuple[tuple[str, ...], str], ...] = (
    (("simulate", "--t-end", "0"), "--t-end"),
    (("simulate", "--t-end", "1e300"), "--t-end"),
    (("simulate", "--t-end", "1", "--samples", "100000000"), "samples"),
    (("simulate", "--t-end", "1", "--samples", "1"), "samples"),
    (("simulate", "--t-end", "1", "--initial", "x_c=1e300"), "--initial x_c"),
    (("simulate", "--t-end", "1", "--initial", "beta=nan,0"), "--initial beta"),
    (("simulate", "--t-end", "1", "--initial", "blorb=1"), "--initial"),
    (("simulate", "--t-end", "1", "--ramp", "100:1e300:1"), "--ramp TO"),
    (("simulate", "--t-end", "1", "--ramp", ""), "--ramp"),
    (("simulate", "--t-end", "1", "--ramp", "1:2"), "--ramp"),
    (("simulate", "--t-end", "1", "--method", "euler"), "method"),
    (("simulate", "--t-end", "1", "--rtol", "2"), "rtol"),
    (("continue", "--param", "operation.speed", "--from", "100", "--to", "1e300"), "--to"),
    (("continue", "--param", "operation.speed", "--from", "-500 rpm", "--to", "1"), "--from"),
    (("continue", "--param", "rotor.blorb", "--from", "1", "--to", "2"), "rotor.blorb"),
    (
        ("continue", "--param", "operation.speed", "--from", "1", "--to", "2", "--points", "1"),
        "points",
    ),
    (("sweep", "--grid", "operation.speed=50:500:1000000000000", "--out", "x.zarr"), "COUNT"),
    (("sweep", "--grid", "operation.speed=50:500:1e18", "--out", "x.zarr"), "COUNT"),
    (("basins", "--samples", "0"), "--samples"),
    (("basins", "--limit", "1", "--t-end", "5"), "--limit"),
    (("equilibria", "--set", "rotor.mass"), "--set"),
)


if __name__ == "__main__":
    for item in corpus():
        print(item.name, item.key, item.value)
