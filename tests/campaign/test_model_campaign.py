"""The model-generated SYNTHETIC campaign: labelled SYNTHETIC, registered, loadable, its header states the hidden
truth, and the generator reproduces it."""
import importlib.util

import numpy as np
import pandas as pd
import pytest

from workbench import datasets
from workbench.campaign.uncertainty import load_uncertainty
from workbench.io import load_events

NAME = "synthetic/model_campaign_events.csv"


def _generator():
    spec = importlib.util.spec_from_file_location("gen", datasets.DATA_DIR / "synthetic" / "generate_model_campaign.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_shipped_labelled_and_in_range():
    ev = load_events(datasets.path(NAME))
    assert int(ev.attrs["synthetic"]) == 1 and ev.sizes["event"] == 300
    d = ev["diameter"].values
    q = ev["wheel_load"].values
    assert d.min() >= 0.870 and d.max() <= 0.916 and q.min() >= 13e3 and q.max() <= 24e3
    text = (datasets.DATA_DIR / NAME).read_text()
    gen = _generator()
    for k, v in gen.TRUTH.items():
        assert f"{k}={v:g}" in text.splitlines()[2]
    model = load_uncertainty()                      # the truth lies inside every declared range
    for h in model.hyper:
        assert h.low <= gen.TRUTH[h.name] <= h.high


@pytest.mark.slow
def test_generator_reproduces_the_file():
    gen = _generator()
    df = gen.campaign()
    shipped = pd.read_csv(datasets.DATA_DIR / NAME, comment="#")
    pd.testing.assert_frame_equal(df.reset_index(drop=True), shipped, check_dtype=False)
    assert np.isfinite(shipped["frequency [Hz]"]).all()
