"""The facade refuses what the physics cannot be and what is not what it looks like: absurd speed, contact stiffness
and load (the declared ranges, workbench.ranges), ``stationary="no"`` (not truthy-accepted), a wheel modal model
that is neither a Dataset nor a path; a path is loaded; NaN frictions or directions are errors, never "stable"."""
from pathlib import Path

import numpy as np
import pytest

from tests.modal_models import SYNTH
from workbench import datasets, ranges
from workbench.case import SquealCase, paper_case
from workbench.errors import DataError, ModelError
from workbench.io import load_wheel_modes
from workbench.squeal.directions import direction_crossings, direction_map

SHIPPED = datasets.path("wheel/wheel_modes_type_A_916mm.csv")


@pytest.mark.parametrize("override, argument, value", [
    ({"speed": 3e8}, "speed", 3e8),
    ({"kh": 1e30}, "kh", 1e30),
    ({"wheel_load": 1e12}, "wheel_load", 1e12),
])
def test_absurd_operating_points_are_refused_by_the_declared_ranges(override, argument, value):
    with pytest.raises(ModelError) as info:
        paper_case(wheel_modes=SYNTH, **override)
    assert info.value.argument == argument and ranges.RANGES[argument].rule() in str(info.value)
    assert not ranges.RANGES[argument].contains(value)


@pytest.mark.parametrize("override, argument", [({"speed": np.nan}, "speed"), ({"kh": -8e8}, "kh"),
                                                ({"wheel_load": np.inf}, "wheel_load"), ({"speed": "fast"}, "speed"),
                                                ({"kh": "big"}, "kh"), ({"wheel_load": "heavy"}, "wheel_load")])
def test_nan_negative_and_text_operating_points_are_refused(override, argument):
    with pytest.raises(ModelError) as info:
        paper_case(wheel_modes=SYNTH, **override)
    assert info.value.argument == argument


@pytest.mark.parametrize("flag", ["no", "False", 0, 1, None, [True]])
def test_stationary_is_a_bool_not_a_truthy_value(flag):
    with pytest.raises(ModelError, match="stationary: must be True or False"):
        paper_case(wheel_modes=SYNTH, stationary=flag)
    case = paper_case(wheel_modes=SYNTH)
    with pytest.raises(ModelError, match="stationary: must be True or False"):
        case.replace(stationary=flag)
    if flag is not None:             # None keeps the case's rotation
        with pytest.raises(ModelError, match="stationary: must be True or False"):
            case.direction_map([0.0], [0.3], stationary=flag)
    assert paper_case(wheel_modes=SYNTH, stationary=np.bool_(True)).stationary


@pytest.mark.parametrize("kind", [str, Path])
def test_wheel_modes_given_as_a_path_is_loaded(kind):
    case = paper_case(wheel_modes=kind(SHIPPED))
    expected = load_wheel_modes(SHIPPED)
    assert list(case.wheel_modes.mode.values) == list(expected.mode.values)
    np.testing.assert_array_equal(case.wheel_modes.frequency.values, expected.frequency.values)


def test_wheel_modes_that_is_no_model_or_no_file_is_a_clear_error(tmp_path):
    with pytest.raises(DataError, match="does not exist"):
        paper_case(wheel_modes=str(tmp_path / "x.csv"))
    for bad in (3, {"mode": ["(2,C)"]}, np.zeros(3)):
        with pytest.raises(ModelError, match="wheel_modes: must be a wheel modal model"):
            paper_case(wheel_modes=bad)
    with pytest.raises(ModelError, match="diameter: must be a number"):
        paper_case(wheel_modes=SYNTH, diameter="916")
    with pytest.raises(ModelError, match="wheel_modes: must be a wheel modal model"):
        SquealCase(wheel_modes="x.csv", creep=None, contact=None, track=None)


@pytest.mark.parametrize("phi, mu, argument", [
    ([0.0, np.nan], [0.3], "phi"),
    ([np.inf], [0.3], "phi"),
    ([0.0], [np.nan, 0.3], "mu"),
    ([0.0], [0.3, np.inf], "mu"),
    ([0.0], [-0.1], "mu"),
])
def test_nan_friction_or_direction_is_an_error_not_stable(phi, mu, argument):
    mobility = paper_case(wheel_modes=SYNTH).mobility_operator
    with pytest.raises(ModelError) as info:
        direction_map(mobility, phi, mu, f_max=2000.0)
    assert info.value.argument == argument
    if argument == "phi":
        with pytest.raises(ModelError, match="^phi: directions must be finite"):
            direction_crossings(mobility, phi, f_max=2000.0)
