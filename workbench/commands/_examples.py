"""Examples shown at the end of every ``--help`` (``workbench CMD --help``): command lines that run as written
(``tests/test_cli_help.py`` parses each of them with the real parser)."""
from __future__ import annotations

import argparse

__all__ = ["EXAMPLES", "attach_examples"]

# command (as typed after "workbench") -> [(command line after "workbench", what it does)]
EXAMPLES: dict[str, list[tuple[str, str]]] = {
    "": [("validate --out out/validate", "the main job: the shipped campaign against the model"),
         ("stability --out out/stability", "the stability chart of the paper's case (Fig. 10)"),
         ("report --quick --out out/report", "the notebooks executed into one HTML report"),
         ("data list", "the shipped data files with their status"),
         ("CMD --help", "the options and examples of one command")],
    "data": [("data list", "the registered data files"),
             ("data show synthetic/campaign_events.csv", "summary of a shipped file (by registry name)"),
             ("data show my_events.csv", "check a file of your own: every problem listed, exit code 2")],
    "data list": [("data list", "the registered data files, their status and description")],
    "data show": [("data show paper/modal_test_type_A.csv", "Table 2 as loaded (SI units)"),
                  ("data show my_events.csv", "check a campaign file of your own before validating it"),
                  ("data show synthetic/receptance_type_A_916mm.uff --directions 3:3,1:1",
                   "a UFF 58 file with its direction map")],
    "figures": [("figures --out out/figures", "Nyquist plot of H, Figs. 9, 12, 13, 14, 16 of the paper's case"),
                ("figures --kh 6e8 --out out/figures-6e8", "the same at kH = 6e8 N/m")],
    "calibrate": [("calibrate --events data/synthetic/model_campaign_events.csv --out out/calibrate-known",
                   "the campaign the model generated (the known answer), calibrated"),
                  ("calibrate --events my_events.csv --no-mcmc --out out/my-calibration",
                   "your own campaign, MAP + Laplace only (faster)")],
    "compare": [("compare --out out/compare", "the paper's claims against the shipped modal model"),
                ("compare --with-paper-fe --out out/compare", "with the columns of the paper's FE frequencies")],
    "directions": [("directions --out out/directions", "Fig. 21, 1 deg x 71 friction levels"),
                   ("directions --dphi 5 --nmu 15 --out out/directions-coarse", "a coarse map in a few seconds")],
    "mechanism": [("mechanism --out out/mechanism", "Figs. 11, 17, 18 at the (2,C) backward instability"),
                  ("mechanism --wave forward --creepage -0.6 --out out/mechanism-forward",
                   "the forward wave, destabilised by negative creepage"),
                  ("mechanism --diameter 900 --out out/mechanism-900", "the worn wheel at 900 mm")],
    "mobility": [("mobility --out out/mobility", "Fig. 6-like mobilities, 0.1-6000 Hz"),
                 ("mobility --fmin 4000 --fmax 4500 --df 0.01 --out out/mobility-zoom", "a zoom on the (2,C) waves")],
    "report": [("report --out out/report", "full run (the validation as 'workbench validate')"),
               ("report --quick --out out/report-quick", "reduced resampling and creepage prior"),
               ("report --only validation --out out/report-validation", "one notebook of notebooks/report.toml")],
    "sensitivity": [("sensitivity --out out/sensitivity", "all default parameters and factors"),
                    ("sensitivity --parameters kh damping --factors 0.8,1.25 --creepage 0.5:1.0:0.01 "
                     "--out out/sensitivity-quick", "two parameters on a coarse creepage sweep")],
    "stability": [("stability --out out/stability", "Fig. 10: kH = 8e8 N/m"),
                  ("stability --kh 6e8 --out out/stability-6e8", "Fig. 15: kH = 6e8 N/m"),
                  ("stability --diameter 880 --out out/stability-880", "the worn wheel: modes at 880 mm")],
    "validate": [("validate --out out/validate", "the shipped SYNTHETIC campaign, wheel type A, with the calibration"),
                 ("validate --no-calibrate --out out/validate-forward", "the forward model only (about 20 s)"),
                 ("validate --events my_events.csv --out out/my-validation", "your own campaign (data/README.md)"),
                 ("validate --wheel-modes my_modes.csv --no-calibrate --out out/my-modes",
                  "your own wheel modal model (load_wheel_modes schema), forward model"),
                 ("validate --n-creepage 11 --n-boot 200 --n-permutations 199 --out out/validate-quick",
                  "a quicker, coarser run")],
    "wheel-modes": [("wheel-modes --out out/wheel_modes.csv", "the shipped default modal model, rebuilt"),
                    ("wheel-modes --frequencies fe --out out/wheel_modes_fe.csv", "our FE frequencies throughout")],
    "wheel-report": [("wheel-report --out out/wheel-report", "FE vs Table 2, updating, df/dD, figures (~2 min)"),
                     ("wheel-report --no-update --out out/wheel-report-quick", "without the model updating")],
}


def _epilog(entries) -> str:
    width = max([len(f"workbench {cmd}") for cmd, _ in entries if len(f"workbench {cmd}") <= 60] or [0])
    lines = ["examples:"]
    for cmd, what in entries:
        line = f"workbench {cmd}"
        lines.append(f"  {line:<{width}}  # {what}" if len(line) <= 60 else f"  {line}\n      # {what}")
    return "\n".join(lines)


def attach_examples(parser: argparse.ArgumentParser, prefix: str = "") -> None:
    """Give ``parser`` and each of its subcommand parsers the examples of :data:`EXAMPLES` as ``--help`` epilog.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The top-level parser (``prefix`` ``""``) or a subcommand's.
    prefix : str
        The command the parser stands for (``"data"``, ``"data show"``).
    """
    if prefix in EXAMPLES and not parser.epilog:
        parser.epilog = _epilog(EXAMPLES[prefix])
        if parser.formatter_class is argparse.HelpFormatter:
            parser.formatter_class = argparse.RawDescriptionHelpFormatter
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                attach_examples(sub, f"{prefix} {name}".strip())
