"""Fixtures of the report tests: one quick ``workbench report`` per test session, shared by the report test and
the browser test (executing the notebooks takes about a minute)."""
from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory):
    """The directory of ``workbench report --quick`` (the notebooks of notebooks/report.toml, quick parameters)."""
    pytest.importorskip("jupytext")
    pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    pytest.importorskip("markdown_it")
    from workbench.cli import main
    out = tmp_path_factory.mktemp("report") / "report"
    assert main(["report", "--quick", "--out", str(out)]) == 0
    return out
