"""``validate`` models a wheel type only with that type's modal data: the shipped modal test (Table 2) and the FE
modal model are of wheel type A, so another type is refused at once (it was run silently on type A's modes: 73 of
75 type B events unassigned); ``--modal-test FILE`` replaces Table 2."""
from __future__ import annotations

import time

import numpy as np
import pytest

from workbench.campaign.validate import MODELLED_WHEEL_TYPE, select_step, validate
from workbench.cli import main
from workbench.datasets import fetch
from workbench.errors import ModelError


def test_other_wheel_type_refused(shipped_events):
    types = set(np.asarray(shipped_events["wheel_type"].values).astype(str))
    assert {"A", "B"} <= types and MODELLED_WHEEL_TYPE == "A"
    with pytest.raises(ModelError, match="wheel type 'B' has no modal data"):
        select_step(shipped_events, wheel_type="B")
    with pytest.raises(ModelError, match="wheel type 'B' has no modal data"):
        validate(shipped_events, wheel_type="B", progress=False)


def test_cli_other_wheel_type_exit_2_before_work(tmp_path, capsys):
    t0 = time.perf_counter()
    assert main(["validate", "--wheel-type", "B", "--out", str(tmp_path / "v"), "--no-progress"]) == 2
    assert time.perf_counter() - t0 < 30
    err = capsys.readouterr().err
    assert "has no modal data" in err and "Traceback" not in err
    assert not (tmp_path / "v").exists()


def test_cli_modal_test_option(tmp_path, capsys):
    bad = tmp_path / "modal.csv"
    bad.write_text("mode,frequency_measured [Hz]\n\"(2,C)\",-5\n", encoding="utf-8")
    assert main(["validate", "--modal-test", str(bad), "--out", str(tmp_path / "v"), "--no-progress"]) == 2
    assert "modal.csv" in capsys.readouterr().err


@pytest.mark.slow
def test_modal_test_given_equals_default(tmp_path, pick_events):
    """Table 2 given as a file (a copy) gives the same assignment and regression check as the default."""
    copy = tmp_path / "table2.csv"
    copy.write_bytes(fetch("paper/modal_test_type_A.csv").read_bytes())
    ev = pick_events(8, 4, 4)
    fast = dict(n_creepage=3, n_boot=20, n_permutations=19, progress=False, scheduler="sync")
    a = validate(ev, **fast)
    b = validate(ev, modal_test=copy, **fast)
    assert b.selected.modal_test.identical(a.selected.modal_test) or \
        b.selected.modal_test.drop_attrs().equals(a.selected.modal_test.drop_attrs())
    assert a.scored.report.scores.equals(b.scored.report.scores)
