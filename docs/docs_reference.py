"""The manual's generated references: the CLI from its argparse tree, scene files from the schema.

Both come from the code that owns them (``kinetoscope.cli.build_parser`` and
``kinetoscope.scene_schema.schema_markdown``), so the manual cannot drift from the program.
"""

from __future__ import annotations

import argparse


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:  # argparse keeps its sub-commands only here
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _usage(parser: argparse.ArgumentParser) -> str:
    return " ".join(parser.format_usage().split())[len("usage: "):]


def _option_rows(parser: argparse.ArgumentParser) -> list[str]:
    rows = []
    for action in parser._actions:
        if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
            continue
        names = ", ".join(f"`{s}`" for s in action.option_strings) or f"`{action.dest}`"
        text = (action.help or "").replace("|", "\\|").replace("\n", " ")
        if action.choices and not isinstance(action.choices, dict):
            text += " (one of: " + ", ".join(str(c) for c in action.choices) + ")"
        rows.append(f"| {names} | {text} |")
    return rows


def cli_reference() -> str:
    """The ``kinetoscope`` command line as Markdown: one section per command."""
    from kinetoscope.cli import build_parser

    parser = build_parser()
    out = ["# The command line", "",
           "Generated from the program's own argument parser. Every command takes `--help`;",
           "`--json` prints a machine-readable result on stdout. Exit status: 0 on success, 2 on",
           "bad input (one line on stderr, no traceback), 1 on an internal error.", ""]
    for name, sub in _subparsers(parser).items():
        out += [f"## `kinetoscope {name}`", "", (sub.description or "").strip(), "",
                "```text", _usage(sub), "```", "", "| argument | meaning |", "|---|---|"]
        out += _option_rows(sub) + [""]
    return "\n".join(out) + "\n"


def scene_reference() -> str:
    """The scene-file schema as Markdown."""
    from kinetoscope.scene_schema import schema_markdown

    return "# Scene files: the schema\n\nGenerated from the schema the loader checks against.\n\n" \
        + schema_markdown() + "\n"
