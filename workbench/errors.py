"""Exception classes of the workbench.

``DataError`` is raised by the loaders: it holds every problem found in a file (not just the first), each with the
file, the row as numbered in the file (1-based physical line for text files, record number for UFF), the column,
the offending value and the rule it breaks.  ``ModelError`` is raised by model functions for physically invalid
input and names the argument; ``OptionError`` (a ``ModelError``) names a command-line option outside its range.
``OutputError`` (a ``DataError``) is raised for an output path that cannot become a complete output directory,
before any work is done.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable

__all__ = ["WorkbenchError", "DataError", "ModelError", "OptionError", "OutputError", "Problem"]


class WorkbenchError(Exception):
    """Base class of all errors raised by the workbench on purpose."""


@dataclass(frozen=True)
class Problem:
    """One problem of one file: where it is, what was found and which rule it breaks.

    Parameters
    ----------
    file : str
        The file (or table) name.
    row : int or None
        Row as numbered in the file (1-based physical line of a text file, record number of a UFF file).
    column : str or None
        The column (as the header names it) or field.
    value : object
        The offending value.
    rule : str
        The rule it breaks, in words.
    """

    file: str
    row: int | None
    column: str | None
    value: Any
    rule: str

    def __str__(self) -> str:
        where = [self.file]
        if self.row is not None:
            where.append(f"row {self.row}")
        if self.column is not None:
            where.append(f"column {self.column!r}")
        return f"{', '.join(where)}: value {self.value!r}: {self.rule}"

    def to_dict(self) -> dict:
        """The problem as a plain dict.

        Returns
        -------
        dict
            Keys ``file``, ``row``, ``column``, ``value``, ``rule``.
        """
        return {"file": self.file, "row": self.row, "column": self.column, "value": self.value, "rule": self.rule}


class DataError(WorkbenchError, ValueError):
    """A file (or table) broke one or more validation rules; ``problems`` lists them all."""

    def __init__(self, problems: Iterable[Problem], summary: str | None = None):
        self.problems: list[Problem] = list(problems)
        if not self.problems:
            raise ValueError("DataError needs at least one problem")
        files = sorted({p.file for p in self.problems})
        head = summary or f"{len(self.problems)} problem(s) in {', '.join(files)}"
        super().__init__(head + ":\n" + "\n".join(f"  - {p}" for p in self.problems))


class ModelError(WorkbenchError, ValueError):
    """Physically invalid input to a model function; the message names the argument."""

    def __init__(self, argument: str, message: str):
        self.argument = argument
        super().__init__(f"{argument}: {message}")


class OptionError(ModelError):
    """A command-line option outside its range, or asking for more work than a command accepts; ``argument`` is
    the option as typed (``--df``)."""


class OutputError(DataError):
    """An output path that cannot be written: it names the path and the rule (an existing file, a device, a path
    under a file, not writable, a directory that is not a workbench output, in use by another run)."""

    def __init__(self, path, rule: str):
        self.path = str(path)
        super().__init__([Problem(self.path, None, None, self.path, rule)])
