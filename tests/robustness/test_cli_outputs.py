"""``--out`` of every command is checked before any work (an existing file, /dev/null, a path under a file, an
unwritable place, a directory that is not a workbench output, a directory another run is writing into); every
command that writes a directory writes it atomically with manifest.json (files and inputs); a failure during the
work leaves the previous directory as it was; bad input files are refused before the work starts."""
import importlib
import json

import numpy as np
import pytest

from workbench import datasets
from workbench.cli import main
from workbench.io.atomic import MANIFEST, atomic_output, verify_manifest

DIRECTORY_COMMANDS = ["mobility", "stability", "directions", "mechanism", "sensitivity", "compare", "validate",
                      "wheel-report"]
SMALL_MOBILITY = ["mobility", "--fmin", "100", "--fmax", "110", "--df", "1"]


@pytest.fixture
def no_work(monkeypatch):
    """Starting the computation fails the test (the output path must have been refused before)."""
    def started(*args, **kwargs):
        raise AssertionError("the work started although --out cannot be written")
    for module, name in (("workbench.case", "paper_case"), ("workbench.campaign.validate", "validate"),
                         ("workbench.wheel_model", "build_wheel_modes"), ("workbench.wheel_report", "build_report")):
        monkeypatch.setattr(importlib.import_module(module), name, started)


def run_cli(argv, capsys):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    captured = capsys.readouterr()
    return code, captured.err, captured.out


def _bad_targets(tmp_path):
    (tmp_path / "file.txt").write_text("x")
    (tmp_path / "theirs").mkdir()
    (tmp_path / "theirs" / "notes.txt").write_text("not ours")
    return {"existing file": (tmp_path / "file.txt", "is an existing file"),
            "device": ("/dev/null", "not a directory (a device or a pipe)"),
            "under a file": (tmp_path / "file.txt" / "out", "lies under"),
            "unwritable": ("/proc/self/out", "cannot be written"),
            "foreign directory": (tmp_path / "theirs", "is not an output directory of the workbench")}


@pytest.mark.parametrize("command", DIRECTORY_COMMANDS)
@pytest.mark.parametrize("kind", ["existing file", "device", "under a file", "unwritable", "foreign directory"])
def test_out_that_cannot_be_written_is_refused_before_any_work(command, kind, tmp_path, capsys, no_work):
    target, words = _bad_targets(tmp_path)[kind]
    before = sorted(p.name for p in tmp_path.rglob("*"))
    code, err, _ = run_cli([command, "--out", target], capsys)
    assert code == 2 and words in err and "Traceback" not in err, err
    assert sorted(p.name for p in tmp_path.rglob("*")) == before          # nothing written, nothing removed


@pytest.mark.parametrize("kind, words", [("directory", "is a directory"), ("device", "not a regular file"),
                                         ("under a file", "lies under"), ("unwritable", "cannot be written")])
def test_wheel_modes_out_file_is_checked_before_any_work(kind, words, tmp_path, capsys, no_work):
    (tmp_path / "file.txt").write_text("x")
    target = {"directory": tmp_path, "device": "/dev/null", "under a file": tmp_path / "file.txt" / "m.csv",
              "unwritable": "/proc/self/m.csv"}[kind]
    code, err, _ = run_cli(["wheel-modes", "--out", target], capsys)
    assert code == 2 and words in err and "Traceback" not in err, err


def test_a_run_writes_its_files_and_a_manifest_and_a_rerun_replaces_them(tmp_path, capsys):
    out = tmp_path / "mob"
    modes = datasets.path("wheel/wheel_modes_type_A_916mm.csv")
    code, err, stdout = run_cli(SMALL_MOBILITY + ["--wheel-modes", modes, "--out", out], capsys)
    assert code == 0, err
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "mobility.nc", "mobility.png", "mobility_total.png"]
    assert verify_manifest(out) == [] and f"wrote {out / 'mobility.nc'}" in stdout
    doc = json.loads((out / MANIFEST).read_text())
    assert doc["command"] == "workbench mobility" and set(doc["files"]) == {"mobility.nc", "mobility.png",
                                                                           "mobility_total.png"}
    inputs = doc["inputs"]
    assert inputs["fmin"] == 100.0 and inputs["df"] == 1.0
    assert inputs["wheel_modes"] == {"path": str(modes.resolve()), "sha256": datasets.sha256(modes)}
    assert inputs["data"]["registry_sha256"] == datasets.sha256(datasets.REGISTRY)
    (out / "stale.txt").write_text("from an older run")
    assert verify_manifest(out) == ["stale.txt: not listed in the manifest"]
    code, err, _ = run_cli(SMALL_MOBILITY + ["--speed", "50", "--out", out], capsys)
    assert code == 0, err
    assert verify_manifest(out) == [] and not (out / "stale.txt").exists()           # replaced as a whole
    assert json.loads((out / MANIFEST).read_text())["inputs"]["speed"] == 50.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mob"]                     # no temporary, no lock left


def test_a_failure_during_the_work_leaves_the_previous_directory(tmp_path, capsys, monkeypatch):
    out = tmp_path / "mob"
    assert run_cli(SMALL_MOBILITY + ["--out", out], capsys)[0] == 0
    previous = (out / MANIFEST).read_text()
    import workbench.plots
    from workbench.errors import ModelError

    def fails(*args, **kwargs):
        raise ModelError("figure", "fails while the files are being written")
    monkeypatch.setattr(workbench.plots, "plot_mobility", fails)          # after mobility.nc was written
    code, err, _ = run_cli(SMALL_MOBILITY + ["--speed", "50", "--out", out], capsys)
    assert code == 2 and "fails while the files are being written" in err
    assert (out / MANIFEST).read_text() == previous and verify_manifest(out) == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mob"]


def test_a_second_run_into_a_directory_in_use_is_refused_at_once(tmp_path, capsys, no_work):
    out = tmp_path / "out"
    with atomic_output(out, command="another run"):                      # holds the lock as a running command does
        for command in DIRECTORY_COMMANDS:
            code, err, _ = run_cli([command, "--out", out], capsys)
            assert code == 2 and "another run (pid" in err and "Traceback" not in err, (command, err)


def test_validate_refuses_bad_input_files_before_the_model_runs(tmp_path, capsys, no_work):
    bad = tmp_path / "loads.csv"
    bad.write_text("wagon,wheel_load [kN],position\nW1,20,leading\nW2,heavy,leading\n")
    code, err, _ = run_cli(["validate", "--wheel-loads", bad, "--out", tmp_path / "v"], capsys)
    assert code == 2 and "loads.csv" in err and "heavy" in err and "Traceback" not in err, err
    events = tmp_path / "events.csv"
    events.write_text("event_id,diameter [mm],wheel_load [kN],frequency [Hz]\nE1,900,20,fast\n")
    code, err, _ = run_cli(["validate", "--events", events, "--out", tmp_path / "v"], capsys)
    assert code == 2 and "events.csv" in err and "fast" in err, err
    code, err, _ = run_cli(["validate", "--wheel-loads", tmp_path / "missing.csv", "--out", tmp_path / "v"], capsys)
    assert code == 2 and "missing.csv" in err, err
    assert not (tmp_path / "v").exists()


def test_wheel_modes_replaces_its_file_atomically(tmp_path, capsys, monkeypatch):
    import workbench.io.modal
    import workbench.wheel_model
    from workbench.io import load_wheel_modes
    shipped = load_wheel_modes(datasets.path("wheel/wheel_modes_type_A_916mm.csv"))
    shipped.attrs.update(frequencies="measured", mode_0C_mass=float(shipped.modal_mass.sel(mode="(0,C)")))
    monkeypatch.setattr(workbench.wheel_model, "build_wheel_modes", lambda **kw: shipped)
    monkeypatch.setattr(workbench.wheel_model, "comment_for", lambda ds: "test model")
    target = tmp_path / "modes.csv"
    assert run_cli(["wheel-modes", "--out", target], capsys)[0] == 0
    written = target.read_bytes()
    np.testing.assert_allclose(load_wheel_modes(target).frequency.values, shipped.frequency.values, rtol=1e-9)
    real_writer = workbench.io.modal.write_wheel_modes

    def half_then_fail(ds, path, **kw):
        real_writer(ds, path, **kw)
        path.write_text(path.read_text()[:100])            # a half-written file ...
        raise OSError(28, "No space left on device")       # ... and the disk is full
    monkeypatch.setattr(workbench.io.modal, "write_wheel_modes", half_then_fail)
    with pytest.raises(OSError):
        main(["wheel-modes", "--out", str(target)])
    assert target.read_bytes() == written                  # the previous file, whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["modes.csv"]
