"""Arguments shared by the model commands: the case (paper_case overrides).

``--diameter`` sets the rolling radius and, unless ``--wheel-modes`` gives a modal model, the modal model of the
worn wheel at that diameter (``workbench.wheel_model.wheel_modes_at``, the FE wear sweep with the measured levels):
a chart at 880 mm is the worn wheel's, not the 916 mm modes turning at another speed."""
from __future__ import annotations

import argparse
from pathlib import Path


def case_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--wheel-modes", type=Path, help="wheel modal model CSV (load_wheel_modes schema); "
                                                   "default: the shipped FE-derived model")
    p.add_argument("--kh", type=float, help="Hertzian contact stiffness [N/m] (default 8e8, Sec. 5.2)")
    p.add_argument("--speed", type=float, help="speed [km/h] (default 60)")
    p.add_argument("--diameter", type=float, help="wheel diameter [mm] (default 916): the rolling radius and, "
                                                   "without --wheel-modes, the modal model at that diameter (FE "
                                                   "wear sweep, 870-916 mm)")
    p.add_argument("--stationary", action="store_true", help="non-rotating wheel (Omega = 0)")


def check_case_options(args) -> None:
    """Range-check the case options before any work (``workbench.commands._options``)."""
    from ._options import in_range, number
    in_range("--kh", args.kh, "kh")
    in_range("--speed", args.speed, "speed", per_si=3.6, unit="km/h")
    number("--diameter", args.diameter, low=300.0, high=1500.0, unit="mm",
           why="railway wheels are 0.3 to 1.5 m in diameter")


def case_from(args):
    from ..case import paper_case
    check_case_options(args)
    from ..io import load_wheel_modes
    over = {}
    if args.wheel_modes is not None:
        over["wheel_modes"] = load_wheel_modes(args.wheel_modes)
    if args.kh is not None:
        over["kh"] = args.kh
    if args.speed is not None:
        over["speed"] = args.speed / 3.6
    if args.diameter is not None:
        over["diameter"] = args.diameter * 1e-3
        if args.wheel_modes is None:         # the worn wheel's modes, not the 916 mm model's
            from ..wheel_model import wheel_modes_at
            over["wheel_modes"] = wheel_modes_at(args.diameter * 1e-3, frequencies="measured")
    if args.stationary:
        over["stationary"] = True
    return paper_case(**over)
