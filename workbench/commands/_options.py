"""Checks of the command-line options, made before any work, shared by every command.

* every numeric option against its declared range, in the option's own unit (``--speed`` in km/h is the range of
  ``workbench.ranges.RANGES["speed"]`` times 3.6): :func:`in_range`, :func:`number`;
* the size of the work (a ``--df 1e-6`` asks for 6e9 frequencies, a creepage step of 1e-7 % for 1.2e7 creepages):
  :func:`work_size`, refused above the limits of :data:`LIMITS`, with the estimated memory in the message;
* the output path (:func:`workbench.io.atomic.check_output_dir`): an existing file, ``/dev/null``, a path under a
  file or in an unwritable directory is refused before the computation; :func:`output` then holds the directory's
  lock for the whole run (a second run into the same ``--out`` is refused at once) and writes everything into a
  temporary directory that replaces ``--out`` when complete, with ``manifest.json``
  (:func:`workbench.io.atomic.atomic_output`).

A refused option is a :class:`~workbench.errors.OptionError` (a ModelError) naming the option
(``--df: must be > 0 Hz; got 0.0``), which ``workbench.cli.main`` prints without a traceback, exit code 2.
"""
from __future__ import annotations

import contextlib
import math
import os
from pathlib import Path
from typing import Iterator

from ..errors import OptionError

__all__ = ["LIMITS", "number", "in_range", "count_of", "work_size", "output", "inputs_of"]

#: the largest work a command accepts: (count, bytes per item, what the item is); the memory per item is measured
#: (``workbench mobility``: 1 kB per frequency; a stability chart about 12 kB per creepage)
LIMITS = {
    "frequencies": (2_000_000, 1024, "frequencies"),
    "creepages": (100_000, 12 * 1024, "creepages"),
    "directions": (36_000, 8 * 1024, "directions (0.01 deg steps)"),
    "frictions": (10_000, 8 * 36_000, "friction levels"),
    "prior": (10_000, 64 * 1024, "creepage prior points per event"),
    "resamples": (100_000, 8 * 4096, "resamples"),
    "iterations": (200, 0, "least-squares iterations (each about 6 FE solves)"),
    "factors": (100, 0, "scale factors"),
}


def _size(nbytes: float) -> str:
    for unit in ("B", "kiB", "MiB", "GiB", "TiB", "PiB"):
        if nbytes < 1024 or unit == "PiB":
            return f"{nbytes:.3g} {unit}"
        nbytes /= 1024
    return ""  # pragma: no cover


def number(option: str, value, *, low: float = -math.inf, high: float = math.inf, low_open: bool = False,
           high_open: bool = False, unit: str = "1", why: str = "", integer: bool = False):
    """An option's value if it is a finite number inside ``[low, high]`` (bounds open as asked).

    Parameters
    ----------
    option : str
        The option as the user types it (``"--dphi"``).
    value : float or int or None
        Its value; None (option not given) is returned as it is.
    low, high : float
        The limits [the option's unit].
    low_open, high_open : bool
        Whether a limit itself is excluded.
    unit : str
        The option's unit (``"1"`` for a number without unit).
    why : str
        The reason for the limits (quoted in the message).
    integer : bool
        The value must be an integer.

    Returns
    -------
    float or int or None
        ``value``; an OptionError naming the option if it is NaN, infinite or outside.
    """
    from ..ranges import Range  # numpy: not at import time (``workbench --help`` stays light)
    if value is None:
        return None
    rng = Range(option, unit, float(low), float(high), low_open, high_open, why)
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise OptionError(option, f"must be a number [{unit}], got {value!r}") from None
    if not math.isfinite(v) or not bool(rng.contains(v)) or (integer and v != int(v)):
        what = rng.rule() if math.isfinite(low) or math.isfinite(high) else "must be a finite number"
        if integer:
            what = what.replace("must be", "must be an integer", 1)
        if not math.isfinite(v):
            what += " (not NaN or infinite)"
        raise OptionError(option, f"{what}; got {value!r}" + (f" ({why})" if why else ""))
    return value


def in_range(option: str, value, name: str, *, per_si: float = 1.0, unit: str | None = None):
    """An option's value checked against the declared range ``workbench.ranges.RANGES[name]`` in the option's unit.

    Parameters
    ----------
    option : str
        The option (``"--speed"``).
    value : float or None
        Its value in the option's unit; None is returned as it is.
    name : str
        The declared range (``"speed"``).
    per_si : float
        Option units per SI unit (3.6 for km/h, 100 for a creepage in percent, 1e3 for mm).
    unit : str, optional
        The option's unit (default the range's SI unit).

    Returns
    -------
    float or None
        ``value``; an OptionError naming the option, the value and the range in the option's unit otherwise.
    """
    from ..ranges import RANGES
    r = RANGES[name]
    return number(option, value, low=r.low * per_si, high=r.high * per_si, low_open=r.low_open,
                  high_open=r.high_open, unit=unit or r.unit, why=r.why)


def count_of(start: float, stop: float, step: float) -> float:
    """The number of points of ``start, start + step, ..., <= stop`` (as the commands' grids count them).

    Parameters
    ----------
    start, stop, step : float
        The grid (``step > 0``).

    Returns
    -------
    float
        The count (a float: it may be astronomically large before it is refused).
    """
    return math.floor((stop - start) / step + 1e-9) + 1.0


def work_size(option: str, count: float, kind: str, hint: str = "") -> int:
    """Refuse, before any work, a run whose size exceeds :data:`LIMITS` (``kind``).

    Parameters
    ----------
    option : str
        The option that decides the size (``"--df"``).
    count : float
        The number of items the options ask for.
    kind : str
        A key of :data:`LIMITS` (``"frequencies"``, ``"creepages"``, ...).
    hint : str
        What to change (quoted in the message).

    Returns
    -------
    int
        ``count``; an OptionError naming the option, the count, the estimated memory and the limit otherwise.
    """
    limit, per_item, what = LIMITS[kind]
    if not (count <= limit):        # NaN included
        mem = f" (about {_size(count * per_item)} of memory)" if per_item and math.isfinite(count) else ""
        cap = f" (about {_size(limit * per_item)})" if per_item else ""
        raise OptionError(option, f"asks for {count:.3g} {what}{mem}; at most {limit:,} are accepted{cap}"
                                 + (f": {hint}" if hint else ""))
    if count < 1:
        raise OptionError(option, f"gives no {what} at all ({count:g})" + (f": {hint}" if hint else ""))
    return int(count)


def inputs_of(args) -> dict:
    """The options of a run as the manifest records them: input files with their sha256, other values as given.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    dict
        ``{option: value}`` (``out`` and the command's function left out; an existing input file as
        ``{"path", "sha256"}``).
    """
    from ..io.atomic import input_record
    record = {}
    for key, value in sorted(vars(args).items()):
        if key in ("func", "out") or value is None:
            continue
        if isinstance(value, Path) and value.is_file():
            value = input_record(value)
        elif isinstance(value, Path):
            value = str(value)
        elif hasattr(value, "tolist"):
            value = value.tolist()
            if isinstance(value, list) and len(value) > 20:
                value = {"first": value[0], "last": value[-1], "count": len(value)}
        record[key] = value
    from .. import datasets
    record["data"] = {"registry_sha256": datasets.sha256(datasets.REGISTRY),
                      datasets.ENV_DATA_DIR: os.environ.get(datasets.ENV_DATA_DIR)}
    return record


@contextlib.contextmanager
def output(args, command: str) -> Iterator[Path]:
    """The atomic output directory of a command's ``--out`` for the whole run (module docstring).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options (``args.out`` the target).
    command : str
        The command's name (recorded in the manifest).

    Yields
    ------
    pathlib.Path
        The temporary directory to write into; it replaces ``--out`` when the block ends without an exception.
    """
    from ..io.atomic import atomic_output
    with atomic_output(args.out, command=f"workbench {command}", inputs=inputs_of(args)) as tmp:
        yield tmp
