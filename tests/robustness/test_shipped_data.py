"""The model commands and the API read the shipped data by registry name, hash-checked at every read, from
``WORKBENCH_DATA_DIR`` when it is set: an edited shipped file (a TOML of the paper's constants, the wheel modal
model, the campaign) is refused with the rule ``sha256 mismatch``, never used silently; an unedited copy is used."""
import json
import shutil

import pytest
import xarray as xr

from workbench import datasets
from workbench.campaign.validate import select_step
from workbench.case import default_wheel_modes
from workbench.cli import main
from workbench.errors import DataError
from workbench.io.atomic import MANIFEST

SMALL_MOBILITY = ["mobility", "--fmin", "100", "--fmax", "110", "--df", "1"]


@pytest.fixture
def data_copy(tmp_path, monkeypatch):
    """A copy of the shipped data/ set as WORKBENCH_DATA_DIR."""
    copy = tmp_path / "data"
    shutil.copytree(datasets.DATA_DIR, copy, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    monkeypatch.setenv(datasets.ENV_DATA_DIR, str(copy))
    return copy


def _edit(path, old, new):
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


def test_an_unedited_copy_is_used_and_recorded(data_copy, tmp_path, capsys):
    out = tmp_path / "mob"
    assert main(SMALL_MOBILITY + ["--out", str(out)]) == 0, capsys.readouterr().err
    with xr.open_dataset(out / "mobility.nc") as ds:
        source = ds.attrs["case_wheel_modes_source"]
    assert source == str(data_copy / "wheel" / "wheel_modes_type_A_916mm.csv")
    record = json.loads((out / MANIFEST).read_text())["inputs"]["data"]
    assert record[datasets.ENV_DATA_DIR] == str(data_copy)


@pytest.mark.parametrize("name, old, new", [
    ("paper/contact.toml", "kh_high = 8.0e8", "kh_high = 4.0e8"),
    ("paper/creep.toml", "mu0 = 0.64", "mu0 = 0.32"),
    ("paper/track.toml", "[", "# a comment changes the bytes too\n["),
    ("wheel/wheel_modes_type_A_916mm.csv", "(2,C)", "(2,C) "),
])
def test_an_edited_shipped_file_is_refused_by_the_model_commands(data_copy, tmp_path, capsys, name, old, new):
    _edit(data_copy / name, old, new)
    out = tmp_path / "mob"
    code = main(SMALL_MOBILITY + ["--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "sha256 mismatch" in err and name in err and "Traceback" not in err, err
    assert not out.exists()


def test_an_edited_shipped_file_is_refused_by_the_api(data_copy):
    _edit(data_copy / "wheel" / "wheel_modes_type_A_916mm.csv", "(2,C)", "(2,C) ")
    with pytest.raises(DataError, match="sha256 mismatch"):
        default_wheel_modes()
    _edit(data_copy / "synthetic" / "campaign_events.csv", "\n", "\n# an edit\n")
    with pytest.raises(DataError, match="sha256 mismatch for registry entry 'synthetic/campaign_events.csv'"):
        select_step(None)


def test_a_missing_file_in_the_data_dir_is_reported_not_replaced_silently(data_copy, tmp_path, capsys, monkeypatch):
    monkeypatch.delenv(datasets.ENV_DATA_URL, raising=False)
    (data_copy / "paper" / "track.toml").unlink()
    code = main(SMALL_MOBILITY + ["--out", str(tmp_path / "mob")])
    err = capsys.readouterr().err
    assert code == 2 and "paper/track.toml" in err and "not found locally" in err, err
