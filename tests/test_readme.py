"""The README's Python block runs as written (from any working directory: it reads shipped files by name), and its
comments' numbers are what it computes."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def _python_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S)


@pytest.mark.slow
def test_readme_python_block_runs(tmp_path, monkeypatch):
    blocks = _python_blocks()
    assert len(blocks) == 1
    monkeypatch.chdir(tmp_path)                  # nothing relative to the repository
    ns: dict = {}
    exec(compile(blocks[0], str(README), "exec"), ns)
    opt, mu = ns["case"].creep.optimum()
    assert (round(opt, 5), round(mu, 3)) == (0.00614, 0.481)       # the comment's numbers
    assert ns["result"].rejected.empty and ns["result"].data.sizes["event"] == ns["events"].sizes["event"]
    assert ns["own"].sizes["event"] == 24 and ns["frf"]["H33"].size > 0
    assert set(ns["chart"].dominant_mode.values.astype(str)) >= {"stable", "(2,C)B"}
