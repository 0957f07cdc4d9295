"""The README's Python session runs as written."""

import doctest
from pathlib import Path


def test_readme_examples() -> None:
    readme = Path(__file__).resolve().parent.parent / "README.md"
    result = doctest.testfile(str(readme), module_relative=False, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 8 and result.failed == 0


def test_readme_parameter_table_is_the_registry() -> None:
    """The table of case parameters in the README is generated from the registry
    (``python -m ballbalancer.case``), so it cannot drift from what the code accepts."""
    from ballbalancer.case import PARAMETERS

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    assert PARAMETERS.markdown_table() in readme
