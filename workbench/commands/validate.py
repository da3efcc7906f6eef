"""``workbench validate``: the squeal model against a field campaign, end to end (assignment, regression, model per
event over a creepage prior, scores with baselines, the paper's hypotheses) -> a report directory.

By default on the shipped SYNTHETIC campaign (data/synthetic/campaign_events.csv), wheel type A."""
from __future__ import annotations

from pathlib import Path


def _positive_int(text: str) -> int:
    import argparse
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {v}")
    return v


def register(sub) -> None:
    p = sub.add_parser("validate", help="validate the squeal model against a field campaign: events.csv, model.nc, "
                                        "scores, hypotheses, figures and summary.md in --out")
    p.add_argument("--events", type=Path, default=None,
                   help="events file (default: the shipped SYNTHETIC campaign data/synthetic/campaign_events.csv)")
    p.add_argument("--wheel-type", default="A", help="wheel type to model (default A; the shipped modal test and FE "
                                                     "modal model are of type A: another type needs its own "
                                                     "--modal-test and --wheel-modes)")
    from ._table_format import table_format_arguments
    table_format_arguments(p)       # --sep, --decimal of --events and --wheel-loads
    p.add_argument("--modal-test", type=Path, default=None,
                   help="modal test of the wheel at 916 mm (Table 2 layout; default data/paper/modal_test_type_A.csv)")
    p.add_argument("--wheel-modes", type=Path, default=None,
                   help="wheel modal model CSV of one's own at 916 mm (load_wheel_modes schema, e.g. from "
                        "'workbench wheel-modes' or a modal fit), moved to each event's diameter along the regression "
                        "slopes (--modal-model shifted); forward model only (--no-calibrate: the calibration samples "
                        "the project FE's tread shapes); default the shipped FE modal model")
    p.add_argument("--out", type=Path, default=Path("out/validate"), help="report directory (default out/validate)")
    p.add_argument("--modal-model", choices=("sweep", "shifted"), default=None,
                   help="wheel modal model at the event diameter: FE diameter sweep (default) or the 916 mm model "
                        "shifted along the per-mode regression / FE slopes (the default with --wheel-modes)")
    p.add_argument("--scheduler", default="threads",
                   help="dask scheduler: threads (default), processes, sync, or a distributed scheduler address")
    p.add_argument("--n-creepage", type=_positive_int, default=41,
                   help="points of the uniform creepage prior 0.50-1.00 %% (default 41)")
    p.add_argument("--load-method", choices=("power", "hertz"), default="power",
                   help="kH from the wheel load: power law through the paper's two points (default) or Hertz")
    p.add_argument("--wheel-loads", type=Path, default=None,
                   help="wheel-load sample for the Fig. 7 plot (default data/synthetic/wheel_loads.csv)")
    p.add_argument("--n-boot", type=_positive_int, default=1000, help="bootstrap replicates (default 1000)")
    p.add_argument("--n-permutations", type=_positive_int, default=999, help="permutations (default 999)")
    p.add_argument("--strict", action="store_true",
                   help="fail on bad events (NaN loads, diameters outside the FE sweep range) instead of leaving "
                        "them out")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-calibrate", action="store_true",
                   help="forward model only: skip the calibration (out/calibration)")
    from .calibrate import add_calibration_options
    add_calibration_options(p, on_by_default=True)
    p.set_defaults(func=run)


def check(args):
    """The options and the input files, before any work; returns the events, the wheel-load sample (None: the
    shipped default), the uncertainty model (None: no calibration), the modal test and the modal model of one's
    own (None: the shipped ones), loaded."""
    from ..errors import OptionError
    from ..io import load_events, load_modal_test, load_wheel_loads, load_wheel_modes
    from ._options import work_size
    if args.wheel_modes is not None and args.modal_model == "sweep":
        raise OptionError("--modal-model", "sweep is the project FE's diameter sweep; a modal model of one's own "
                                           "(--wheel-modes) is moved along straight lines: --modal-model shifted")
    if args.wheel_modes is not None and not args.no_calibrate:
        from ..campaign.validate import CALIBRATE_OWN_MODES
        raise OptionError("--wheel-modes", CALIBRATE_OWN_MODES.replace("calibrate=False, ", ""))
    if args.wheel_type != "A" and (args.modal_test is None or args.wheel_modes is None):
        raise OptionError("--wheel-type", f"wheel type {args.wheel_type!r} has no modal data: the shipped modal "
                                          "test and FE modal model are of type A; give --modal-test and "
                                          "--wheel-modes of that wheel")
    work_size("--n-creepage", args.n_creepage, "prior")
    work_size("--n-boot", args.n_boot, "resamples")
    work_size("--n-permutations", args.n_permutations, "resamples")
    if not args.no_calibrate:
        from .calibrate import check_calibration_options
        check_calibration_options(args)
    _check_scheduler(args.scheduler)
    dialect = dict(sep=args.sep, decimal=args.decimal)     # a CSV of one's own in another dialect (--sep, --decimal)
    # bad files are refused now, not after the model runs
    events = None if args.events is None else load_events(args.events, **dialect)
    wheel_loads = None if args.wheel_loads is None else load_wheel_loads(args.wheel_loads, **dialect)
    modal_test = None if args.modal_test is None else load_modal_test(args.modal_test)
    wheel_modes = None if args.wheel_modes is None else load_wheel_modes(args.wheel_modes)
    return events, wheel_loads, _uncertainty(args), modal_test, wheel_modes      # a bad uncertainty file too


_LOCAL_SCHEDULERS = ("threads", "processes", "sync", "synchronous", "single-threaded")


def _check_scheduler(text: str) -> None:
    """A local scheduler's name, or the address of a distributed scheduler that answers (checked now, in 5 s)."""
    import re
    import socket

    from ..errors import OptionError
    if text in _LOCAL_SCHEDULERS:
        return
    m = re.fullmatch(r"(?:tcp://)?(?P<host>[\w.-]+):(?P<port>\d{1,5})", text)
    if m is None:
        raise OptionError("--scheduler", f"{', '.join(_LOCAL_SCHEDULERS)} or a distributed scheduler address "
                                         f"(tcp://host:port), got {text!r}")
    try:
        socket.create_connection((m["host"], int(m["port"])), timeout=5.0).close()
    except OSError as exc:
        raise OptionError("--scheduler", f"nothing answers at {text} ({exc.strerror or type(exc).__name__}): "
                                         "start the scheduler first or choose a local one") from None


def _uncertainty(args):
    if args.no_calibrate:
        return None
    from ..campaign.uncertainty import load_uncertainty
    return load_uncertainty(args.uncertainty)      # a bad file fails here, before the long work (exit 2)


def run(args) -> int:
    from ._options import output
    events, wheel_loads, uncertainty, modal_test, wheel_modes = check(args)
    with output(args, "validate") as out:
        return _run(args, out, events, wheel_loads, uncertainty, modal_test, wheel_modes)


def _run(args, out, events, wheel_loads, uncertainty, modal_test=None, wheel_modes=None) -> int:
    import warnings

    from ..campaign.summary import headline_text
    from ..campaign.validate import ValidationWarning, validate
    with warnings.catch_warnings():     # each warning is printed once: in the headline below (and in summary.md)
        warnings.simplefilter("ignore", ValidationWarning)
        res = validate(args.events if events is None else events, wheel_type=args.wheel_type, out=out,
                       modal_model=args.modal_model, modal_test=modal_test, scheduler=args.scheduler,
                       n_creepage=args.n_creepage, wheel_loads=wheel_loads, load_method=args.load_method,
                       n_boot=args.n_boot, n_permutations=args.n_permutations,
                       on_bad="error" if args.strict else "warn", progress=not args.no_progress,
                       calibrate=not args.no_calibrate, uncertainty=uncertainty, n_samples=args.n_samples,
                       mcmc=not args.no_mcmc, cache=not args.no_cache, wheel_modes=wheel_modes,
                       targeted=args.targeted, recording_sd=args.recording_sd)
    print(headline_text(res))
    print(f"wrote {len(res.files)} files to {args.out} (summary: {args.out / 'summary.md'})")
    return 0
