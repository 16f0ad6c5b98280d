"""The README is what it is for (issue 21): at most 300 lines, the two quick-start commands CI
runs, and the CLI in one table that names every command the CLI has."""

import argparse
import re
from pathlib import Path

from kinetoscope import cli

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def test_readme_is_at_most_300_lines():
    assert len(README.splitlines()) <= 300


def test_the_quick_start_is_the_two_commands_ci_runs():
    block = re.search(r"<!-- quickstart:begin -->(.*?)<!-- quickstart:end -->", README, re.DOTALL)
    assert block, "README.md has no quick-start block"
    cmds = [line for line in block.group(1).splitlines() if line.startswith("pip install ")]
    assert cmds == ["pip install -e . && kinetoscope demo", "pip install -e '.[test]' && pytest"]
    # .ci/run reads the same markers and runs exactly these lines
    run = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "<!-- quickstart:begin -->" in run and "grep -E '^pip install '" in run


def test_the_cli_table_names_every_command():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    in_table = set(re.findall(r"^\| `kinetoscope ([a-z]+)", README, re.MULTILINE))
    assert in_table == set(sub.choices), (set(sub.choices) - in_table, in_table - set(sub.choices))


def test_ci_builds_the_manual_with_warnings_as_errors():
    """CI runs the README's test command in a fresh environment from the ``test`` extra; the manual's
    build with ``-W`` is one of those tests, and its tools are in the extra (not skipped)."""
    import tomllib

    extra = " ".join(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]["test"])
    for tool in ("sphinx", "myst-parser", "numpydoc"):
        assert tool in extra, tool
    src = (ROOT / "tests" / "docs" / "test_sphinx.py").read_text(encoding="utf-8")
    assert '"-W"' in src and "importorskip" not in src


def test_every_command_but_the_viewer_prints_json():
    """The README: "``--json`` prints one JSON object on stdout". ``view`` opens a window and prints
    nothing, so it has no ``--json``."""
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    without = {name for name, p in sub.choices.items()
               if "--json" not in {o for a in p._actions for o in a.option_strings}}
    assert without == {"view"}, without
