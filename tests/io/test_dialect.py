"""Reading one's own CSV: ``sep``/``decimal`` (a semicolon export with decimal commas reads exactly like the comma
file), the refusal to guess (a header of one cell holding ';' names the option to use), the kind of a table decided
from the columns that mark it (``data show``), and the worked example of data/README.md."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import workbench as wb
from workbench.cli import main
from workbench.commands._table_format import KINDS
from workbench.datasets import DATA_DIR, fetch
from workbench.errors import DataError
from workbench.io import FILE_KINDS, file_kind, load_any

COMMA = ("event_id,wheel_type,diameter [mm],wheel_load [kN],frequency [Hz],speed [km/h],mode\n"
         "E1,A,905.5,21.3,4262.1,60,\"(2,C)\"\nE2,A,899.0,19.8,4285.7,58.5,\"(2,C)\"\n")


@pytest.fixture
def files(tmp_path):
    a, b = tmp_path / "comma.csv", tmp_path / "semi.csv"
    a.write_text(COMMA, encoding="utf-8")
    b.write_text("event_id;wheel_type;diameter [mm];wheel_load [kN];frequency [Hz];speed [km/h];mode\n"
                 "E1;A;905,5;21,3;4262,1;60;(2,C)\nE2;A;899,0;19,8;4285,7;58,5;(2,C)\n", encoding="utf-8")
    return a, b


def test_semicolon_decimal_comma_equals_the_comma_file(files):
    a, b = files
    ref, got = wb.load_events(a), wb.load_events(b, sep=";", decimal=",")
    for v in ("diameter", "wheel_load", "frequency", "speed"):
        np.testing.assert_array_equal(got[v].values, ref[v].values)
    assert list(got["mode"].values) == ["(2,C)", "(2,C)"]      # a label's comma is not a decimal mark


def test_wrong_separator_refused_with_the_option(files):
    a, b = files
    with pytest.raises(DataError, match=r"semicolon-separated but was read with sep=','; read it with sep=';'"):
        wb.load_events(b)
    with pytest.raises(DataError, match=r"comma-separated but was read with sep=';'"):
        wb.load_events(a, sep=";")
    with pytest.raises(DataError, match="decimal comma\\? read the file with decimal=','") as err:
        wb.load_events(b, sep=";")
    assert {p.row for p in err.value.problems} == {2, 3}


def test_dialect_rules(files, tmp_path):
    a, _ = files
    with pytest.raises(DataError, match="must differ"):
        wb.load_events(a, sep=",", decimal=",")
    with pytest.raises(DataError, match="column separator must be one of"):
        wb.load_events(a, sep=":")
    mixed = tmp_path / "mixed.csv"
    mixed.write_text("event_id;diameter [mm];wheel_load [kN];frequency [Hz]\nE1;905,5;21,3;4262,1\n"
                     "E2;899.0;19,8;4285,7\n", encoding="utf-8")
    with pytest.raises(DataError, match="a decimal point in a file read with decimal=','") as err:
        wb.load_events(mixed, sep=";", decimal=",")
    assert [(p.row, p.column) for p in err.value.problems] == [(3, "diameter [mm]")]
    res = wb.load_events(mixed, sep=";", decimal=",", errors="collect")
    assert list(res.data["event"].values) == ["E1"] and list(res.rejected["row"]) == [3]


def test_file_kind_from_marking_columns(tmp_path):
    assert set(KINDS) == set(FILE_KINDS)
    for name, kind in (("synthetic/campaign_events.csv", "events"), ("synthetic/wheel_loads.csv", "wheel-loads"),
                       ("paper/modal_test_type_A.csv", "modal-test"),
                       ("wheel/wheel_modes_type_A_916mm.csv", "wheel-modes")):
        assert load_any(fetch(name)).attrs["kind"] == kind
    assert file_kind(["frequency [Hz]", "H33 real [m/N]", "H33 imag [m/N]"]) == "receptance"
    assert file_kind(["id", "diameter [mm]", "wheel_load [kN]", "frequency [Hz]"]) == "events"
    # an events file without its marking columns was read as a receptance file; now it is refused with the kinds
    with pytest.raises(DataError, match="fit no kind of file.*events: event_id, diameter"):
        file_kind(["wheel_load [kN]", "frequency [Hz]"])
    with pytest.raises(DataError, match=r"more than one kind of file \(events, wheel-loads\)"):
        file_kind(["wagon", "diameter [mm]", "wheel_load [kN]"])


def test_data_show_cli(files, tmp_path, capsys):
    a, b = files
    assert main(["data", "show", str(b)]) == 2
    assert "--sep ';'" in capsys.readouterr().err
    assert main(["data", "show", str(b), "--sep", ";", "--decimal", ","]) == 0
    assert "events file (kind from its columns)" in capsys.readouterr().out
    odd = tmp_path / "odd.csv"
    odd.write_text("wheel_load [kN],frequency [Hz]\n20,4240\n", encoding="utf-8")
    assert main(["data", "show", str(odd)]) == 2
    assert "--kind" in capsys.readouterr().err
    assert main(["data", "show", str(odd), "--kind", "events"]) == 2          # the events rules then speak
    assert "event_id" in capsys.readouterr().err


def test_worked_example_reproduced_and_read(tmp_path):
    """data/examples/own_campaign_semicolon.csv: made by its script (byte for byte), read with sep=';',
    decimal=',' into the same numbers as the synthetic campaign rows it was taken from."""
    path = fetch("examples/own_campaign_semicolon.csv")
    before = path.read_bytes()
    subprocess.run([sys.executable, str(DATA_DIR / "examples" / "make_examples.py")], check=True)
    assert path.read_bytes() == before
    own = wb.load_events(path, sep=";", decimal=",")
    assert own.attrs["synthetic"] == 1 and own.sizes["event"] == 24
    full = wb.load_events(fetch("synthetic/campaign_events.csv")).sel(event=own["event"].values)
    for v in ("diameter", "wheel_load", "frequency", "speed"):
        np.testing.assert_allclose(own[v].values, full[v].values, rtol=1e-12)
