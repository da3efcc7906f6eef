"""``workbench validate`` (the real command, as a subprocess) killed with SIGTERM at random moments of its run leaves
``--out`` either the previous complete directory or the new complete one (its manifest matches its files); two
concurrent runs into one directory: one is refused at once, the other completes.

The runs are kept short with the command's own options (80 events of the shipped SYNTHETIC campaign, 3 creepages,
20 bootstrap replicates); half of the kill moments are drawn over the whole run, half after the first file of the
new directory appeared (the write phase)."""
import json
import os
import random
import signal
import subprocess
import sys
import time

import pytest

from workbench import datasets
from workbench.io.atomic import MANIFEST, verify_manifest

pytestmark = pytest.mark.slow

# the forward model only: the calibration writes into the same atomic directory, and would make each run minutes
OPTIONS = ["--n-creepage", "3", "--n-boot", "20", "--n-permutations", "19", "--no-progress", "--scheduler", "sync",
           "--no-calibrate"]


@pytest.fixture(scope="module")
def events(tmp_path_factory):
    """The shipped campaign's comment lines, header and first 80 events of wheel type A."""
    lines = datasets.fetch("synthetic/campaign_events.csv").read_text(encoding="utf-8").splitlines()
    comments = [line for line in lines if line.startswith("#")]
    rows = [line for line in lines if not line.startswith("#")]
    kept = [row for row in rows[1:] if row.split(",")[1] == "A"][:80]
    path = tmp_path_factory.mktemp("campaign") / "events.csv"
    path.write_text("\n".join(comments + rows[:1] + kept) + "\n", encoding="utf-8")
    return path


def _start(events, out):
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    return subprocess.Popen([sys.executable, "-m", "workbench.cli", "validate", "--events", str(events),
                             "--out", str(out), *OPTIONS], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)


def _state(out):
    """The manifest text of a complete directory (asserting that it is complete)."""
    problems = verify_manifest(out)
    assert problems == [], problems
    return (out / MANIFEST).read_text()


def _first_file_written(out, proc, limit):
    """Wait until a file appears in the run's temporary directory (the write phase began)."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit and proc.poll() is None:
        if any(p.is_file() for tmp in out.parent.glob(f".{out.name}.tmp-*") for p in tmp.iterdir()):
            return True
        time.sleep(0.005)
    return False


def test_sigterm_at_random_moments_of_validate(events, tmp_path):
    out = tmp_path / "report" / "out"
    t0 = time.monotonic()
    first = _start(events, out)
    _, err = first.communicate(timeout=600)
    duration = time.monotonic() - t0
    assert first.returncode == 0, err
    complete = _state(out)
    files = json.loads(complete)["files"]
    assert "summary.md" in files and "events.csv" in files and len(files) >= 20
    rng = random.Random(20261224)
    outcomes = {"previous": 0, "new": 0, "killed while writing": 0}
    for k in range(12):
        proc = _start(events, out)
        writing = False
        if k % 2 == 0:
            time.sleep(rng.uniform(0.0, duration))                        # any moment of the run
        else:
            writing = _first_file_written(out, proc, 2 * duration)
            time.sleep(rng.uniform(0.0, 0.5))                              # a moment of the write phase
        proc.send_signal(signal.SIGTERM)
        proc.communicate(timeout=600)
        assert proc.returncode in (0, -signal.SIGTERM), proc.returncode
        outcomes["killed while writing"] += writing and proc.returncode == -signal.SIGTERM
        now = _state(out)                                                 # complete, whatever the moment
        if now == complete:
            outcomes["previous"] += 1
        else:
            assert proc.returncode == 0 or json.loads(now)["created_utc"] >= json.loads(complete)["created_utc"]
            outcomes["new"] += 1
        complete = now
    print(f"validate run {duration:.1f} s; kills: {outcomes}")
    assert outcomes["previous"] >= 1 and outcomes["killed while writing"] >= 2, outcomes
    last = _start(events, out)                                            # the next run cleans what they left
    assert last.wait(timeout=600) == 0
    _state(out)
    assert sorted(p.name for p in out.parent.iterdir()) == ["out"]


def test_two_concurrent_runs_into_one_directory(events, tmp_path):
    out = tmp_path / "out"
    a = _start(events, out)
    time.sleep(0.2)
    b = _start(events, out)
    results = [p.communicate(timeout=600) for p in (a, b)]
    codes = sorted((a.returncode, b.returncode))
    assert codes == [0, 2], (codes, results)
    refused = results[[a.returncode, b.returncode].index(2)][1]
    assert "another run (pid" in refused and "Traceback" not in refused, refused
    _state(out)
