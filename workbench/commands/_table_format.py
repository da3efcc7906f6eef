"""``--sep`` and ``--decimal``: how a CSV of one's own is written (a semicolon export with decimal commas, as
European spreadsheets write), for ``data show`` and ``validate``; and ``--kind`` of ``data show``."""
from __future__ import annotations

import argparse

__all__ = ["table_format_arguments", "KINDS"]

#: the kinds of ``workbench.io.FILE_KINDS`` (typed again here so that ``--help`` loads no numerical stack; a test
#: checks that the two agree)
KINDS = ("events", "modal-test", "outline", "receptance", "wheel-loads", "wheel-modes")


def table_format_arguments(p: argparse.ArgumentParser) -> None:
    """Add ``--sep`` and ``--decimal`` to a command's parser.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser.
    """
    p.add_argument("--sep", default=",", choices=[",", ";", "\t", "|"], metavar="CHAR",
                   help="CSV column separator: , (default) ; | or a tab ($'\\t')")
    p.add_argument("--decimal", default=".", choices=[".", ","], metavar="CHAR",
                   help="CSV decimal mark: . (default) or , (with --sep ';', as European spreadsheets export)")
