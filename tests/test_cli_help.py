"""``workbench --version`` and the examples at the end of every ``--help``: each example parses with the real
parser (so an option renamed later breaks this test, not a user's copy-paste)."""
from __future__ import annotations

import argparse
import shlex

import pytest

import workbench
from workbench.cli import build_parser, main
from workbench.commands._examples import EXAMPLES


def _parsers(parser, prefix=""):
    yield prefix, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers(sub, f"{prefix} {name}".strip())


def test_version(capsys):
    from importlib import metadata
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    out = capsys.readouterr().out
    assert workbench.__version__ in out and metadata.version("squeal-workbench") == workbench.__version__


def test_every_help_has_examples():
    parsers = dict(_parsers(build_parser()))
    assert {"", "data", "data show", "validate", "stability", "report"} <= set(parsers)
    for name, p in parsers.items():
        assert p.epilog and "examples:" in p.epilog, f"'workbench {name} --help' has no examples"
        assert f"workbench {name}".strip() in p.format_help()


@pytest.mark.parametrize("line", sorted({cmd for entries in EXAMPLES.values() for cmd, _ in entries
                                         if not cmd.startswith("CMD")}))
def test_example_parses(line):
    args = build_parser().parse_args(shlex.split(line))
    assert callable(args.func)


def test_one_out_convention():
    """Every command that writes a directory defaults ``--out`` to ``out/<command>``; only ``wheel-modes``, which
    writes one file (and could otherwise replace the shipped model), requires it."""
    parsers = dict(_parsers(build_parser()))
    seen = 0
    for name, p in parsers.items():
        outs = [a for a in p._actions if "--out" in a.option_strings]
        if not outs:
            continue
        seen += 1
        (out,) = outs
        if name == "wheel-modes":
            assert out.required
        else:
            assert not out.required and str(out.default) == f"out/{name}", (name, out.default)
            assert f"out/{name}" in out.help
    assert seen >= 10
