"""MkDocs hooks: the pages' generated parts, from their one source in the code.

- ``{{ parameter_table }}``: the case parameters (:meth:`ParameterRegistry.markdown_table`,
  the README's table too);
- ``{{ cli_help }}``: every command's ``--help`` text, from the typer application.
"""

from __future__ import annotations

from typing import Any


def _parameter_table() -> str:
    from ballbalancer.case import PARAMETERS

    return PARAMETERS.markdown_table()


def _cli_help() -> str:
    import typer
    from typer.testing import CliRunner

    from ballbalancer.cli import app

    runner = CliRunner()
    env = {"COLUMNS": "100", "TERM": "dumb", "NO_COLOR": "1"}
    names = sorted(typer.main.get_command(app).commands)  # type: ignore[attr-defined]
    parts = ["```text\n" + runner.invoke(app, ["--help"], env=env).output + "```"]
    for name in names:
        text = runner.invoke(app, [name, "--help"], env=env).output
        parts.append(f"## `ballbalancer {name}`\n\n```text\n{text}```")
    return "\n\n".join(parts)


_GENERATED = {"{{ parameter_table }}": _parameter_table, "{{ cli_help }}": _cli_help}


def on_page_markdown(markdown: str, **kwargs: Any) -> str:
    for marker, make in _GENERATED.items():
        if marker in markdown:
            markdown = markdown.replace(marker, make())
    return markdown
