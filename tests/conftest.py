"""Shared fixtures of the test suite (one definition each; test modules never import fixtures from each other).

Data directories: ``test_data`` (``tests/data``), ``bad_files`` (``tests/data/bad``: files that break one rule
each), ``uff_samples`` (``tests/data/uff-samples``: real UFF files of the pyuff project, with their licence).
Models: ``synth_modes`` (the SYNTHETIC wheel modal model of ``tests/modal_models.py``; copy it before changing
it), ``make_modes`` (its factory), ``synth_case`` (``paper_case`` with ``synth_modes``), ``paper_speed`` [m/s]
and ``paper_radius`` [m] (the paper's operating point, from ``workbench.paper``). Reports: ``quick_report`` (one
``workbench report --quick`` per session, for tests/test_notebooks.py and tests/report/).
"""
from pathlib import Path

import pytest

from tests import modal_models

TESTS = Path(__file__).resolve().parent
TEST_DATA = TESTS / "data"


@pytest.fixture(scope="session")
def test_data() -> Path:
    """The directory of the test suite's own data files (bad files, UFF samples with their licence)."""
    return TEST_DATA


@pytest.fixture(scope="session")
def bad_files() -> Path:
    """``tests/data/bad``: files that each break a validation rule of the loaders."""
    return TEST_DATA / "bad"


@pytest.fixture(scope="session")
def uff_samples() -> Path:
    """``tests/data/uff-samples``: UFF files written by other software (pyuff's samples, MIT licence)."""
    return TEST_DATA / "uff-samples"


@pytest.fixture(scope="session")
def make_modes():
    """The factory of SYNTHETIC wheel modal models, ``make_modes(rows)`` (see ``tests/modal_models.py``)."""
    return modal_models.make_modes


@pytest.fixture(scope="session")
def synth_modes():
    """The SYNTHETIC seven-mode wheel modal model (shared: copy it before changing it)."""
    return modal_models.SYNTH


@pytest.fixture(scope="session")
def paper_speed() -> float:
    """The paper's rolling speed, 60 km/h [m/s]."""
    return modal_models.SPEED


@pytest.fixture(scope="session")
def paper_radius() -> float:
    """The rolling radius of wheel type A, half its diameter [m]."""
    return modal_models.RADIUS


@pytest.fixture(scope="session")
def synth_case(synth_modes):
    """The paper's case (``workbench.paper_case``) with the SYNTHETIC wheel modal model."""
    from workbench.case import paper_case
    return paper_case(wheel_modes=synth_modes)


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory):
    """The directory of one ``workbench report --quick`` per session (shared by tests/test_notebooks.py and
    tests/report/) (the notebooks of notebooks/report.toml, quick parameters)."""
    pytest.importorskip("jupytext")
    pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    pytest.importorskip("markdown_it")
    from workbench.cli import main
    out = tmp_path_factory.mktemp("report") / "report"
    assert main(["report", "--quick", "--out", str(out)]) == 0
    return out
