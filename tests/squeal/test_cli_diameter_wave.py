"""``--diameter`` of the model commands gives the worn wheel's modal model (the FE wear sweep at that diameter),
not the 916 mm modes turning at another speed; ``mechanism --wave forward`` at positive creepage says in words
why there is nothing to analyse and what to do."""
from __future__ import annotations

import pytest

from workbench.cli import main
from workbench.io.netcdf import open_dataset
from workbench.wheel_model import wheel_modes_at


def _f2c(diameter_m: float) -> float:
    return float(wheel_modes_at(diameter_m, frequencies="measured")["frequency"].sel(mode="(2,C)"))


def test_stability_diameter_uses_the_worn_modes(tmp_path):
    import numpy as np

    from workbench.case import paper_case
    f880, f916 = _f2c(0.880), _f2c(0.916)
    assert f880 - f916 > 100          # the (2,C) frequency rises by > 100 Hz over 36 mm of wear (df/dD < 0)
    out = tmp_path / "st"
    assert main(["stability", "--diameter", "880", "--creepage", "0.65:0.75:0.05", "--out", str(out)]) == 0
    chart = open_dataset(out / "chart.nc")
    lam = chart["creepage"].values
    worn = paper_case(diameter=0.880, wheel_modes=wheel_modes_at(0.880)).stability_chart(lam)
    new_wheel_modes = paper_case(diameter=0.880).stability_chart(lam)       # what --diameter did before
    np.testing.assert_allclose(chart["dominant_frequency"].values, worn["dominant_frequency"].values, rtol=1e-9)
    assert list(chart["dominant_mode"].values.astype(str)) == list(worn["dominant_mode"].values.astype(str))
    assert np.abs(chart["dominant_frequency"].values - new_wheel_modes["dominant_frequency"].values).max() > 50
    # the instabilities in the squeal band lie near the worn wheel's modes (here 4.40 kHz: (2,C) is at 4.41 kHz)
    f = chart["dominant_squeal_frequency"].values
    assert np.all(np.abs(f - f880) < 30)


def test_mechanism_diameter_uses_the_worn_modes(tmp_path, capsys):
    out = tmp_path / "m"
    assert main(["mechanism", "--diameter", "900", "--out", str(out)]) == 0
    f0 = open_dataset(out / "mechanism.nc").attrs["frequency_unstable"]
    assert f0 == pytest.approx(_f2c(0.900), abs=30) and abs(f0 - _f2c(0.916)) > 40
    # at 880 mm the worn wheel's instability near (2,C) is attributed to (6,R)#2 (the two modes come close in the
    # wear sweep): the (2,C) search says so in words, the (6,R)#2 one finds it
    assert main(["mechanism", "--diameter", "880", "--out", str(out)]) == 2
    assert "(2,C) backward wave is not unstable" in capsys.readouterr().err
    assert main(["mechanism", "--diameter", "880", "--mode", "(6,R)#2", "--out", str(out)]) == 0
    assert open_dataset(out / "mechanism.nc").attrs["frequency_unstable"] == pytest.approx(_f2c(0.880), abs=30)


def test_mechanism_diameter_outside_the_sweep_exit_2(tmp_path, capsys):
    assert main(["mechanism", "--diameter", "700", "--out", str(tmp_path / "m")]) == 2
    assert "diameter" in capsys.readouterr().err


def test_mechanism_forward_wave_message(tmp_path, capsys):
    assert main(["mechanism", "--wave", "forward", "--out", str(tmp_path / "m")]) == 2
    err = capsys.readouterr().err
    assert "forward wave is not unstable at creepage 0.61" in err and "negative creepage" in err
    assert "--frequency" in err and "give frequency=" not in err and "Traceback" not in err
    assert main(["mechanism", "--wave", "forward", "--creepage", "-0.6", "--out", str(tmp_path / "m")]) == 0


def test_mechanism_figures_hold_both_waves(tmp_path):
    """Figs. 11, 17 and 18 cover both (2,C) waves (the paper's Fig. 17 shows both), whatever the model's (2,C)."""
    from workbench.case import paper_case
    case = paper_case()
    f2c = float(case.wheel_modes["frequency"].sel(mode="(2,C)"))
    split = 2 * case.mobility_operator.rotation_rate / (2 * 3.141592653589793)
    out = tmp_path / "m"
    assert main(["mechanism", "--out", str(out)]) == 0
    for name in ("mechanism.nc", "terms.nc"):
        f = open_dataset(out / name)["frequency"].values
        assert f.min() < f2c - split - 2 and f.max() > f2c + split + 2, name
