"""Benchmark: the batched stability-chart kernel (``batch_charts(method="fast")``, ``workbench.squeal.kernel``) side
by side in one run with the per-event path of the campaign runner (``run_events(method="reference")``: one
``SquealCase.stability_chart`` per event, the path before the kernel).

Printed: the machine load (``os.getloadavg``; the machine is shared, so only ratios measured in one run count);
the per-event cost of the per-event path and of the kernel on the same events (41 creepages, target >= 20x); charts
per second of the reference (``batch_charts(method="reference")``: the refined ``stability_chart`` per row) and of
the kernel on the same rows at 41 and 401 creepages; the kernel's throughput in (event, sample) charts per second
at 41 and 401 creepages (target: 401 at most 1.5x the cost of 41) with the tracemalloc peak and the peak RSS; the
cost per row with the modes duplicated x1, x2, x4 (copies shifted in frequency; target: linear or better); the
SYNTHETIC shipped campaign's 300 type-A events x 64 input samples (19 200 rows: damping, natural frequencies and
modal masses perturbed per sample) end to end on two worker processes with one BLAS thread each (target <= 2 min,
peak memory < 4 GB); and the start of ``workbench --help`` against a bare interpreter.

    .venv/bin/python benchmarks/kernel.py [--events 24] [--rows 128] [--ref-rows 6] [--samples 64] [--workers 2]
        [--skip-campaign]
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time
import tracemalloc
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def load() -> str:
    return "load average " + ", ".join(f"{x:.2f}" for x in os.getloadavg()) + f" on {os.cpu_count()} cores"


def shipped_events():
    import workbench as wb
    ev = wb.load_events(wb.datasets.fetch("synthetic/campaign_events.csv"))
    return ev.isel(event=np.flatnonzero(ev["wheel_type"].values == "A"))


def samples(batch, n, seed=0):
    """Each row repeated n times with per-mode perturbations (SYNTHETIC input samples; damping ratios stay <= 1,
    the declared range of ``workbench.ranges``)."""
    from workbench.squeal.batch import ChartBatch
    rng = np.random.default_rng(seed)
    idx = np.repeat(np.arange(batch.rows), n)
    b = batch.subset(idx)
    shape = b.frequency.shape
    return ChartBatch(labels=b.labels, n=b.n, frequency=b.frequency * (1 + rng.uniform(-0.005, 0.005, shape)),
                      damping_ratio=np.minimum(b.damping_ratio * np.exp(rng.uniform(-0.3, 0.3, shape)), 1.0),
                      modal_mass=b.modal_mass * np.exp(rng.uniform(-0.1, 0.1, shape)), psi=b.psi, speed=b.speed,
                      radius=b.radius, contact=b.contact, creep=b.creep, track=b.track)


def duplicated(batch, k):
    """The modes of every row k times: copy j shifted up by 3.7 j Hz (labels made distinct with '#')."""
    from workbench.squeal.batch import ChartBatch
    labels = []
    for j in range(k):
        for lab in batch.labels:
            base, _, num = lab.partition("#")
            labels.append(lab if j == 0 else f"{base}#{int(num or 1) + 10 * j}")
    rep = lambda a: np.concatenate([a] * k, axis=1)  # noqa: E731
    shift = np.concatenate([np.full(len(batch.labels), 3.7 * j) for j in range(k)])
    return ChartBatch(labels=labels, n=np.concatenate([batch.n] * k), frequency=rep(batch.frequency) + shift,
                      damping_ratio=rep(batch.damping_ratio), modal_mass=rep(batch.modal_mass) * k,
                      psi=rep(batch.psi), speed=batch.speed, radius=batch.radius, contact=batch.contact,
                      creep=batch.creep, track=batch.track)


def timed(fun):
    t = time.perf_counter()
    out = fun()
    return time.perf_counter() - t, out


def _charts(args):
    from threadpoolctl import threadpool_limits

    from workbench.squeal.batch import batch_charts
    batch, creepage = args
    cpu = time.process_time()
    with threadpool_limits(limits=1):
        ds = batch_charts(batch, creepage)
    return (ds["dominant_squeal_mode"].values, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss,
            time.process_time() - cpu)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--events", type=int, default=24, help="events of the per-event comparison")
    ap.add_argument("--rows", type=int, default=128, help="rows of the throughput and mode-scaling runs")
    ap.add_argument("--ref-rows", type=int, default=6, help="rows of the reference-vs-kernel charts/s comparison")
    ap.add_argument("--samples", type=int, default=64, help="input samples per event of the campaign run")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--skip-campaign", action="store_true")
    args = ap.parse_args(argv)
    from threadpoolctl import threadpool_limits
    threadpool_limits(limits=1)
    from workbench.campaign import runner
    from workbench.physics.rail import TrackParams
    from workbench.squeal.batch import batch_charts
    from workbench.squeal.kernel import _rail_table
    from workbench.wheel_model import sweep_modes
    print(f"machine: {load()}")
    t, _ = timed(lambda: (sweep_modes(), runner.wheel_modes_for(0.9)))
    t_rail, _ = timed(lambda: _rail_table(TrackParams.from_toml(), runner.F_MAX + 100.0)._splines)
    print(f"one-time set-up (per process): FE sweep and 916 mm model {t:.1f} s; the kernel's rail table {t_rail:.2f} s")
    ev = shipped_events()
    sub = ev.isel(event=np.linspace(0, ev.sizes["event"] - 1, args.events).astype(int))
    prior = runner.creepage_prior()

    # 1. the per-event path against the kernel, the same events, 41 creepages, one process
    runner.clear_cache()
    c0 = time.process_time()
    t_ref, ref = timed(lambda: runner.run_events(sub, prior=prior, scheduler="sync", method="reference",
                                                 progress=False))
    c_ref = time.process_time() - c0
    t_fast, fast = timed(lambda: runner.run_events(sub, prior=prior, scheduler="sync", progress=False))
    c_fast = time.process_time() - c0 - c_ref
    c1 = time.process_time()
    t_again, _ = timed(lambda: runner.run_events(sub, prior=prior, scheduler="sync", progress=False))
    c_again = time.process_time() - c1
    same = np.array_equal(ref["dominant_squeal_mode"].values, fast["dominant_squeal_mode"].values)
    n = sub.sizes["event"]
    print(f"\n1. run_events, {n} events x 41 creepages, one process ({load()}):\n"
          f"   per-event path (method='reference'): {1e3 * t_ref / n:7.1f} ms/event\n"
          f"   batched kernel (method='fast')     : {1e3 * t_fast / n:7.1f} ms/event   ratio {t_ref / t_fast:5.1f}x "
          f"(target >= 20x); same dominant modes: {same}\n"
          f"   CPU time: per-event path {1e3 * c_ref / n:.1f} ms/event, kernel {1e3 * c_fast / n:.1f} ms/event, ratio "
          f"{c_ref / c_fast:.1f}x\n"
          f"   with the rail table's set-up counted in the kernel's run: ratio {t_ref / (t_fast + t_rail):.1f}x; "
          f"kernel run again: {1e3 * t_again / n:.1f} ms/event (CPU {1e3 * c_again / n:.1f}), ratio "
          f"{t_ref / t_again:.1f}x (CPU {c_ref / c_again:.1f}x)")

    # 2. per-event reference charts against the kernel, the same rows, 41 and 401 creepages
    d = np.asarray(ev["diameter"].values, float)
    q = np.asarray(ev["wheel_load"].values, float)
    v = np.where(np.isfinite(ev["speed"].values), ev["speed"].values, runner.DEFAULT_SPEED)
    base = runner.event_batch(d, q, v)
    rows = samples(base.subset(np.arange(args.rows) % base.rows), 1, seed=1)
    lam41, lam401 = prior[0], np.linspace(0.005, 0.010, 401)
    batch_charts(rows.subset([0]), lam41)                      # warm (rail table, imports)
    few = rows.subset(np.arange(args.ref_rows))
    print(f"\n2. charts per second, reference (stability_chart per row) vs kernel, the same {few.rows} rows, one "
          f"process ({load()}):")
    for lam in (lam41, lam401):
        t_r, ref_ds = timed(lambda: batch_charts(few, lam, method="reference"))
        t_f, fast_ds = timed(lambda: batch_charts(few, lam))
        same = np.array_equal(ref_ds["dominant_mode"].values, fast_ds["dominant_mode"].values)
        print(f"   {lam.size:3d} creepages: reference {few.rows / t_r:7.2f} charts/s, kernel {few.rows / t_f:7.1f} "
              f"charts/s, ratio {t_r / t_f:6.1f}x; same dominant modes: {same}")

    # 3. kernel throughput at 41 and 401 creepages, memory
    c0 = time.process_time()
    t41, _ = timed(lambda: batch_charts(rows, lam41))
    c41 = time.process_time() - c0
    t401, _ = timed(lambda: batch_charts(rows, lam401))
    c401 = time.process_time() - c0 - c41
    tracemalloc.start()
    batch_charts(rows, lam41)
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"\n3. batch_charts(method='fast'), {rows.rows} rows, one process ({load()}):\n"
          f"   41 creepages : {rows.rows / t41:7.1f} charts/s ({1e3 * t41 / rows.rows:.2f} ms/row), "
          f"tracemalloc peak {peak:.0f} MiB, process peak RSS so far {rss:.0f} MB\n"
          f"   401 creepages: {rows.rows / t401:7.1f} charts/s ({1e3 * t401 / rows.rows:.2f} ms/row); "
          f"cost 401/41 = {t401 / t41:.2f} (target <= 1.5)\n"
          f"   CPU time: 41 creepages {1e3 * c41 / rows.rows:.2f} ms/row, 401 creepages {1e3 * c401 / rows.rows:.2f} "
          f"ms/row, ratio {c401 / c41:.2f}")

    # 4. scaling with the number of modes
    small = rows.subset(np.arange(min(64, rows.rows)))
    times, cpus = {}, {}
    for k in (1, 2, 4):
        b = duplicated(small, k)
        c0 = time.process_time()
        times[k], _ = timed(lambda: batch_charts(b, lam41))
        cpus[k] = time.process_time() - c0
        print(f"4. modes x{k} ({len(b.labels)} modes): {1e3 * times[k] / b.rows:7.2f} ms/row, "
              f"cost ratio to x1 {times[k] / times[1]:.2f} (linear: {k}); CPU {1e3 * cpus[k] / b.rows:.2f} ms/row, "
              f"ratio {cpus[k] / cpus[1]:.2f}")

    # 5. CLI start
    py = [sys.executable, "-c", "pass"]
    cli = [sys.executable, "-c", "from workbench.cli import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n"
                                 "    pass"]
    t_py = min(timed(lambda: subprocess.run(py, capture_output=True))[0] for _ in range(5))
    t_cli = min(timed(lambda: subprocess.run(cli, capture_output=True))[0] for _ in range(5))
    print(f"\n5. workbench --help: {t_cli:.3f} s, bare interpreter {t_py:.3f} s (best of 5; target well under 0.3 s)")

    if args.skip_campaign:
        return
    # 6. the shipped campaign x samples on worker processes, end to end
    t0 = time.perf_counter()
    batch = samples(runner.event_batch(d, q, v), args.samples, seed=2)
    t_build = time.perf_counter() - t0
    parts = np.array_split(np.arange(batch.rows), 8 * args.workers)
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        res = list(pool.map(_charts, [(batch.subset(p), lam41) for p in parts]))
    el = time.perf_counter() - t0
    child = max(r[1] for r in res) / 1024.0
    cpu = sum(r[2] for r in res)
    main_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    stable = np.mean(np.concatenate([r[0].ravel() for r in res]) == "stable")
    print(f"\n6. shipped campaign {d.size} events x {args.samples} samples = {batch.rows} rows x 41 creepages on "
          f"{args.workers} processes ({load()}):\n"
          f"   end to end {el:.1f} s (batch built in {t_build:.1f} s), {batch.rows / el:.0f} charts/s; kernel CPU "
          f"time in the workers {cpu:.1f} s ({1e3 * cpu / batch.rows:.2f} ms/row: {cpu / args.workers:.0f} s on "
          f"{args.workers} free cores); peak RSS "
          f"main {main_mb:.0f} MB, worker {child:.0f} MB; target <= 120 s, < 4 GB: "
          f"{'OK' if el <= 120 and main_mb + args.workers * child < 4096 else 'MISSED'}; "
          f"share of stable (row, creepage): {stable:.3f}")


if __name__ == "__main__":
    main()
