"""``workbench calibrate``: the uncertainty model's hyperparameters fitted to a campaign (run bank, MAP + Laplace,
emcee), the held-out scores against the baselines and the forward model, what the model cannot explain, the
hypotheses, Sobol indices and figures -> a report directory (written atomically)."""
from __future__ import annotations

from pathlib import Path


def _count(minimum: int):
    def parse(text: str) -> int:
        import argparse
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {v}")
        return v
    return parse


def add_calibration_options(p, *, on_by_default: bool) -> None:
    """The options shared by ``calibrate`` and ``validate``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser.
    on_by_default : bool
        Unused marker (both commands calibrate by default).
    """
    p.add_argument("--uncertainty", type=Path, default=None,
                   help="uncertainty model TOML (default: the shipped data/campaign/uncertainty.toml)")
    p.add_argument("--n-samples", type=_count(16), default=64,
                   help="input samples per event of the run bank (default 64, at least 16)")
    p.add_argument("--no-mcmc", action="store_true", help="MAP + Laplace approximation only (no emcee)")
    p.add_argument("--no-cache", action="store_true", help="do not read or write the run-bank cache")
    p.add_argument("--targeted", action="store_true",
                   help="after a first fit, run a second run bank from the posterior-predictive proposal and "
                        "calibrate on both (balance heuristic): a larger effective sample size per event for a "
                        "second bank's cost")
    p.add_argument("--recording-sd", type=float, default=None, metavar="HZ",
                   help="sd [Hz] of the campaign's frequency measurement, with which the model's squeal is "
                        "recorded and labelled (the observation model); default: the campaign's own bound, the "
                        "pooled fitted sd of the lines the events are assigned to")


def check_calibration_options(args) -> None:
    """Refuse bad calibration option values before any work (OptionError, exit 2).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.
    """
    from ._options import number, work_size
    work_size("--n-samples", args.n_samples, "resamples")
    number("--recording-sd", args.recording_sd, low=0.0, unit="Hz",
           why="a measurement scatter; 0 labels the run at its own frequency")


def register(sub) -> None:
    p = sub.add_parser("calibrate", help="fit the uncertainty model to a campaign and score it on held-out events")
    p.add_argument("--events", type=Path, required=True, help="events file (CSV/Excel/Parquet, load_events schema)")
    p.add_argument("--wheel-type", default="A", help="wheel type to model (default A)")
    p.add_argument("--out", type=Path, default=Path("out/calibrate"),
                   help="report directory (default out/calibrate; replaced atomically)")
    p.add_argument("--scheduler", default="threads",
                   help="dask scheduler: threads (default), processes, sync, or a distributed scheduler address")
    p.add_argument("--n-boot", type=_count(1), default=1000, help="bootstrap replicates (default 1000)")
    p.add_argument("--n-permutations", type=_count(1), default=999, help="permutations (default 999)")
    add_calibration_options(p, on_by_default=True)
    p.set_defaults(func=run)


class _NoCalibration(Exception):
    """Too few scored events: nothing is written (the previous directory stays)."""


def run(args) -> int:
    try:
        return _run(args)
    except _NoCalibration:
        print("no calibration: fewer than 10 scored events; nothing written")
        return 1


def _run(args) -> int:
    from ..campaign.calibrated import calibration_headline, write_calibration
    from ..campaign.uncertainty import load_uncertainty
    from ..campaign.validate import validate
    from ..io import load_events
    from ..io.atomic import atomic_output, check_output_dir, input_record
    from ._options import work_size
    from .validate import _check_scheduler
    out = check_output_dir(args.out)                 # before any work: exit 2 on a bad path
    work_size("--n-boot", args.n_boot, "resamples")
    work_size("--n-permutations", args.n_permutations, "resamples")
    check_calibration_options(args)
    _check_scheduler(args.scheduler)
    events = load_events(args.events)                # DataError -> exit 2
    um = load_uncertainty(args.uncertainty)
    inputs = {"events": input_record(args.events), "uncertainty": input_record(um.file)}
    with atomic_output(out, command="calibrate", inputs=inputs) as tmp:     # the lock for the whole run
        res = validate(events, wheel_type=args.wheel_type, out=None, scheduler=args.scheduler, n_boot=args.n_boot,
                       n_permutations=args.n_permutations, progress=False, calibrate=True, uncertainty=um,
                       n_samples=args.n_samples, mcmc=not args.no_mcmc, cache=not args.no_cache,
                       targeted=args.targeted, recording_sd=args.recording_sd)
        if res.calibration is None:
            raise _NoCalibration()
        files = write_calibration(res.calibration, tmp, synthetic=res.synthetic)
    print(calibration_headline(res.calibration))
    print(f"wrote {len(files)} files to {out} (summary: {out / 'summary.md'})")
    return 0
