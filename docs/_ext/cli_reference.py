"""The ``emdamper-cli`` directive: every command's ``--help``, from the parser itself.

The reference is generated at build time from :mod:`emdamper.cli`, so it
cannot drift from the code: a new option appears in it the next build.
"""

from __future__ import annotations

import os

from docutils import nodes
from docutils.parsers.rst import Directive
from sphinx.application import Sphinx


def _help(command: str | None) -> str:
    from emdamper.cli import _parser

    os.environ["COLUMNS"] = "88"  # the same wrapping on every machine
    parser = _parser([command] if command else [])
    if command is None:
        return parser.format_help()
    subparsers = next(a for a in parser._actions if a.dest == "command")
    return subparsers.choices[command].format_help()


class CliReference(Directive):
    """One section per command, each with its full help (options and examples)."""

    has_content = False

    def run(self) -> list[nodes.Node]:
        """The top-level help, then a section per command."""
        from emdamper.cli import COMMANDS

        result: list[nodes.Node] = [nodes.literal_block(text=_help(None), language="text")]
        for command, (_, summary) in COMMANDS.items():
            section = nodes.section(ids=[f"command-{command}"])
            section += nodes.title(text=f"emdamper {command}")
            section += nodes.paragraph(text=summary[0].upper() + summary[1:] + ".")
            section += nodes.literal_block(text=_help(command), language="text")
            result.append(section)
        return result


def setup(app: Sphinx) -> dict[str, object]:
    """Register the directive."""
    app.add_directive("emdamper-cli", CliReference)
    return {"parallel_read_safe": True}
