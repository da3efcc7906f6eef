"""The workbench installs the ordinary way: a built wheel carries the data (package ``workbench.data``), and the
installed package runs ``paper_case()`` and ``workbench validate`` from a directory outside the checkout."""
import os
import subprocess
import sys
import sysconfig
import tomllib
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_every_package_directory_is_listed_in_pyproject():
    listed = set(tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "workbench").rglob("__init__.py")}
    assert found | {"workbench.data"} == listed


@pytest.mark.slow
def test_wheel_installs_and_runs_outside_the_checkout(tmp_path):
    dist = tmp_path / "dist"
    subprocess.run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", str(dist), str(ROOT)],
                   check=True, capture_output=True, cwd=tmp_path)
    wheel = next(dist.glob("squeal_workbench-*.whl"))
    env_dir = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    # the dependencies come from this test environment's site-packages (a path, not a site dir: its .pth files,
    # among them the editable install of the checkout, are not processed); the workbench itself from the wheel
    site = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               check=True, capture_output=True, text=True).stdout.strip())
    (site / "_deps_of_the_test_env.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([str(py), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)], check=True,
                   capture_output=True)
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith("WORKBENCH_")}
    env["WORKBENCH_CACHE_DIR"] = str(tmp_path / "cache")
    code = ("import workbench, workbench.datasets as d; from pathlib import Path; "
            "assert Path(workbench.__file__).is_relative_to(Path(r'%s')), workbench.__file__; "
            "assert d.DATA_DIR.is_relative_to(Path(r'%s')), d.DATA_DIR; "
            "from workbench.campaign.uncertainty import load_uncertainty; load_uncertainty(); "
            "c = workbench.paper_case(); print(c.summary()['modes'])") % (site, site)
    out = subprocess.run([str(py), "-c", code], capture_output=True, text=True, cwd=work, env=env)
    assert out.returncode == 0, out.stderr[-3000:]
    assert int(out.stdout.strip()) > 20
    run = subprocess.run([str(env_dir / "bin" / "workbench"), "validate", "--out", str(work / "v"), "--n-boot", "50",
                          "--n-permutations", "49", "--no-progress", "--no-calibrate"],
                         capture_output=True, text=True, cwd=work, env=env)
    assert run.returncode == 0, run.stderr[-3000:]
    summary = (work / "v" / "summary.md").read_text()
    assert summary.startswith("**SYNTHETIC")


HEAVY = ("xarray", "scipy", "pandas", "matplotlib", "workbench.case", "workbench.physics", "workbench.io")


def _loaded_after(code: str) -> list[str]:
    """The heavy modules loaded by ``code`` in a fresh interpreter."""
    probe = code + f"\nimport sys\nprint('LOADED:' + ','.join(m for m in {HEAVY!r} if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", probe], check=True, capture_output=True, text=True, cwd=ROOT)
    line = [x for x in out.stdout.splitlines() if x.startswith("LOADED:")][-1]
    return [m for m in line.removeprefix("LOADED:").split(",") if m]


def test_light_imports_do_not_load_the_numerical_stack():
    assert _loaded_after("import workbench.errors, workbench.labels, workbench.datasets") == []
    assert _loaded_after("import workbench as wb\nwb.__version__") == []
    help_code = ("from workbench.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass")
    assert _loaded_after(help_code) == []
    assert "workbench.io" in _loaded_after("import workbench as wb\nwb.load_events")


def test_every_public_name_resolves():
    import workbench as wb
    assert set(wb.__all__) == set(wb._EXPORTS) | {"__version__"}
    for name in wb.__all__:
        assert getattr(wb, name) is not None, name
    namespace = {}
    exec("from workbench import *", namespace)
    assert set(wb.__all__) <= set(namespace)
    assert wb.LoadResult is __import__("workbench.io", fromlist=["LoadResult"]).LoadResult
    with pytest.raises(AttributeError):
        wb.no_such_name  # noqa: B018
