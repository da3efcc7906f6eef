"""Every numeric option of every command is range-checked, and the size of the work it asks for is checked, BEFORE
any work: a clear message naming the option, exit code 2, no traceback, no output directory.

"Before any work" is asserted, not timed: the functions that would start the computation are replaced by ones that
fail the test if they are ever called."""
import importlib

import pytest

from workbench.cli import main


@pytest.fixture
def no_work(monkeypatch):
    """Starting the computation fails the test (the options must have been refused before)."""
    def started(*args, **kwargs):
        raise AssertionError("the work started although an option is out of range")
    for module, name in (("workbench.case", "paper_case"), ("workbench.campaign.validate", "validate"),
                         ("workbench.wheel_model", "build_wheel_modes"), ("workbench.wheel_report", "build_report")):
        monkeypatch.setattr(importlib.import_module(module), name, started)


def run_cli(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:          # argparse's own errors (an option's type) exit with 2 as well
        code = exc.code
    return code, capsys.readouterr().err


# (command and options, what the message must say)
RANGE_CASES = [
    ("stability --creepage 0:inf:1", "stop: must be > -100 % and < 100 %"),
    ("stability --creepage nan:1:0.1", "start: must be > -100 %"),
    ("stability --creepage 0.3:150:0.1", "stop: must be > -100 % and < 100 %"),
    ("stability --creepage 0.3:1.5:0", "step: must be > 0 %"),
    ("stability --creepage 1.5:0.3:0.1", "the sweep runs upwards"),
    ("stability --fmax nan", "--fmax: must be > 0 Hz and <= 20000 Hz"),
    ("stability --fmax 0", "--fmax: must be > 0 Hz"),
    ("stability --squeal-band 6000 500", "--squeal-band: must be > 6000 Hz"),
    ("stability --kh 1e30", "--kh: must be >= 1e+07 N/m and <= 1e+11 N/m"),
    ("stability --speed 1e9", "--speed: must be > 0 km/h and <= 576 km/h"),
    ("stability --speed -60", "--speed: must be > 0 km/h"),
    ("stability --diameter 5", "--diameter: must be >= 300 mm and <= 1500 mm"),
    ("mobility --df 0", "--df: must be > 0 Hz"),
    ("mobility --df -0.1", "--df: must be > 0 Hz"),
    ("mobility --df nan", "--df: must be > 0 Hz (not NaN or infinite)"),
    ("mobility --fmin nan", "--fmin: must be > 0 Hz"),
    ("mobility --fmax 1e9", "--fmax: must be > 0 Hz and <= 20000 Hz"),
    ("mobility --fmin 100 --fmax 10", "--fmax: must be >= 100 Hz"),
    ("directions --dphi 0", "--dphi: must be > 0 deg and <= 360 deg"),
    ("directions --dphi nan", "--dphi: must be > 0 deg"),
    ("directions --nmu 0", "--nmu: must be an integer >= 1"),
    ("directions --mu-max nan", "--mu-max: must be >= 0 and <= 1"),
    ("directions --mu-max 5", "--mu-max: must be >= 0 and <= 1"),
    ("directions --fmax inf", "--fmax: must be > 0 Hz and <= 20000 Hz (not NaN or infinite)"),
    ("mechanism --frequency nan", "--frequency: must be > 0 Hz and <= 20000 Hz"),
    ("mechanism --frequency -5", "--frequency: must be > 0 Hz"),
    ("mechanism --creepage 200", "--creepage: must be > -100 % and < 100 %"),
    ("mechanism --creepage nan", "--creepage: must be > -100 %"),
    ("mechanism --window 10 5", "--window: must be > 10 Hz"),
    ("mechanism --window 0 100", "--window: must be > 0 Hz"),
    ("sensitivity --factors 1,inf", "factors must be positive finite numbers"),
    ("sensitivity --factors 0,1", "factors must be positive finite numbers"),
    ("sensitivity --creepage 0:inf:1", "stop: must be > -100 %"),
    ("sensitivity --fmax nan", "--fmax: must be > 0 Hz"),
    ("sensitivity --parameters no_such_parameter", "parameters"),
    ("compare --kh 1e30", "--kh: must be >= 1e+07 N/m"),
    ("compare --speed nan", "--speed: must be > 0 km/h"),
    ("validate --n-creepage 0", "must be >= 1"),
    ("validate --n-permutations 0", "must be >= 1"),
    ("wheel-modes --refine 0", "--refine: must be an integer >= 1 and <= 6"),
    ("wheel-modes --element-size 0", "--element-size: must be >= 1 mm"),
    ("wheel-modes --element-size nan", "--element-size: must be >= 1 mm"),
    ("wheel-modes --mode-0c-mass -1", "--mode-0c-mass: must be > 0 kg"),
    ("wheel-modes --contact nan,105", "--contact: must be > 0 mm"),
    ("wheel-modes --rim-radius 0", "--rim-radius: must be > 0 mm"),
    ("wheel-report --max-nfev 0", "--max-nfev: must be an integer >= 1"),
]

# options that are in range one by one but ask for far more work than a run can do
SIZE_CASES = [
    ("stability --creepage 0.3:1.5:1e-7", "asks for 1.2e+07 creepages (about 137 GiB of memory)"),
    ("stability --creepage 0.3:1.5:1e-300", "asks for 1.2e+300 creepages"),
    ("sensitivity --creepage 0.3:1.5:1e-6", "asks for 1.2e+06 creepages"),
    ("mobility --df 1e-6", "asks for 6e+09 frequencies (about 5.59 TiB of memory)"),
    ("mobility --fmin 1 --fmax 20000 --df 0.005", "asks for 4e+06 frequencies"),
    ("directions --dphi 1e-6", "asks for 3.6e+08 directions"),
    ("directions --nmu 100000000", "asks for 1e+08 friction levels"),
    ("validate --n-boot 1000000000", "asks for 1e+09 resamples"),
    ("validate --n-creepage 100000000", "asks for 1e+08 creepage prior points"),
    ("wheel-report --max-nfev 100000", "asks for 1e+05 least-squares iterations"),
]


def _argv(text, tmp_path):
    argv = text.split()
    target = tmp_path / ("modes.csv" if argv[0] == "wheel-modes" else "out")
    return argv + ["--out", str(target)], target


@pytest.mark.parametrize("text, words", RANGE_CASES, ids=[c[0] for c in RANGE_CASES])
def test_option_out_of_range_is_refused_before_any_work(text, words, tmp_path, capsys, no_work):
    argv, target = _argv(text, tmp_path)
    code, err = run_cli(argv, capsys)
    assert code == 2, err
    assert words in err and "Traceback" not in err, err
    assert not target.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("text, words", SIZE_CASES, ids=[c[0] for c in SIZE_CASES])
def test_work_too_large_is_refused_before_any_work(text, words, tmp_path, capsys, no_work):
    argv, target = _argv(text, tmp_path)
    code, err = run_cli(argv, capsys)
    assert code == 2, err
    assert words in err and "at most" in err and "Traceback" not in err, err
    assert not target.exists()


def test_the_defaults_and_the_papers_values_pass_the_checks():
    """The checks refuse only what is out of range: every default and the paper's operating points pass."""
    from types import SimpleNamespace

    from workbench.commands import directions, mechanism, mobility, stability
    case = dict(kh=8e8, speed=60.0, diameter=916.0, wheel_modes=None, stationary=False)
    assert mobility.check(SimpleNamespace(**case, fmin=0.1, fmax=6000.0, df=0.1)) == 60000
    stability.check(SimpleNamespace(**case, fmax=6000.0, squeal_band=[500.0, 6000.0]))
    directions.check(SimpleNamespace(**case, dphi=1.0, nmu=71, mu_max=0.7, fmax=6000.0))
    mechanism.check(SimpleNamespace(**case, creepage=0.62, frequency=4200.0, window=[4150.0, 4250.0]))
    assert stability._sweep("0.3:1.5:0.005").size == 241
    assert stability._sweep("-1.5:1.5:0.01").size == 301


@pytest.mark.parametrize("argv, words", [
    (["--factors", "1000"], "kh: must be >= 1e+07 N/m and <= 1e+11 N/m"),
    (["--parameters", "modal_mass(2,C)", "--factors", "1e9"], "modes.modal_mass: must be > 0 kg and <= 1e+06 kg"),
])
def test_sensitivity_factor_out_of_a_parameters_range_is_refused_before_the_charts(argv, words, tmp_path, capsys,
                                                                                  monkeypatch):
    import workbench.case

    def started(*args, **kwargs):
        raise AssertionError("a chart was computed although a factor is out of range")
    monkeypatch.setattr(workbench.case.SquealCase, "stability_chart", started)
    code, err = run_cli(["sensitivity", *argv, "--out", str(tmp_path / "out")], capsys)
    assert code == 2 and words in err and "Traceback" not in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("scheduler, words", [("foo", "or a distributed scheduler address"),
                                              ("tcp://127.0.0.1:1", "nothing answers at tcp://127.0.0.1:1")])
def test_validate_scheduler_is_checked_before_any_work(scheduler, words, tmp_path, capsys, no_work):
    code, err = run_cli(["validate", "--scheduler", scheduler, "--out", str(tmp_path / "v")], capsys)
    assert code == 2 and words in err and "Traceback" not in err, err
