"""The on-disk FE sweep cache carries a sha256 checksum: a cache file that was edited (frequencies shifted by 251 Hz),
damaged, or has no checksum is never used but recomputed, with a CacheWarning naming the file; the cache lives
under WORKBENCH_CACHE_DIR, the one cache variable of the workbench (the data downloads use it too)."""
import warnings

import numpy as np
import pytest
import xarray as xr

from workbench import datasets
from workbench.wheelfe import sweep as sweep_module
from workbench.wheelfe.assemble import Material
from workbench.wheelfe.geometry import WheelGeometry
from workbench.wheelfe.sweep import CacheWarning, _cached, cache_dir

SMALL = dict(diameters=(0.916, 0.900), n_max=2, f_max=2.0e3, label_f_max=1.5e3, refine=1, min_mac=0.5)


def _sweep(folder):
    """The small sweep through the disk cache in ``folder``, bypassing the in-memory cache."""
    k = SMALL
    return _cached.__wrapped__(WheelGeometry(), k["diameters"], k["n_max"], k["f_max"], k["label_f_max"],
                               k["refine"], Material(), 0.012, k["min_mac"], str(folder))


@pytest.fixture(scope="module")
def cached(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fe_cache")
    first = _sweep(folder)
    (path,) = folder.glob("diameter_sweep_*.nc")
    return folder, path, first


def _recompute_counter(monkeypatch):
    calls = []
    real = sweep_module.diameter_sweep

    def counted(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)
    monkeypatch.setattr(sweep_module, "diameter_sweep", counted)
    return calls


def test_a_cache_with_its_checksum_is_read_back(cached, monkeypatch):
    folder, path, first = cached
    checksum = path.with_name(path.name + ".sha256")
    assert checksum.read_text().split()[0] == datasets.sha256(path)
    calls = _recompute_counter(monkeypatch)
    with warnings.catch_warnings():
        warnings.simplefilter("error", CacheWarning)
        again = _sweep(folder)
    assert calls == []                                           # read, not recomputed
    np.testing.assert_array_equal(again.frequency.values, first.frequency.values)


def _expect_recomputed(folder, first, monkeypatch, words):
    calls = _recompute_counter(monkeypatch)
    with pytest.warns(CacheWarning, match=words):
        again = _sweep(folder)
    assert calls == [1]
    # a recomputation repeats the eigen solves: equal to their rounding (1.3e-12 relative seen), not bit for bit
    np.testing.assert_allclose(again.frequency.values, first.frequency.values, rtol=1e-10, equal_nan=True)
    (path,) = folder.glob("diameter_sweep_*.nc")                 # and the cache is whole again
    assert path.with_name(path.name + ".sha256").read_text().split()[0] == datasets.sha256(path)


def test_an_edited_cache_is_recomputed_not_used(cached, monkeypatch):
    folder, path, first = cached
    with xr.open_dataset(path, engine="h5netcdf") as f:
        edited = f.load()
    edited["frequency"] = edited["frequency"] + 251.0            # the audit's edit: every frequency +251 Hz
    edited.to_netcdf(path, engine="h5netcdf")
    _expect_recomputed(folder, first, monkeypatch, "does not match its checksum")


def test_a_damaged_or_unchecksummed_cache_is_recomputed(cached, monkeypatch):
    folder, path, first = cached
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF                                 # one flipped byte
    path.write_bytes(bytes(data))
    _expect_recomputed(folder, first, monkeypatch, "does not match its checksum")
    path.with_name(path.name + ".sha256").unlink()
    _expect_recomputed(folder, first, monkeypatch, "has no checksum")


def test_one_cache_variable_for_every_cache(tmp_path, monkeypatch):
    monkeypatch.setenv(datasets.ENV_CACHE_DIR, str(tmp_path))
    monkeypatch.setenv("WORKBENCH_CACHE", str(tmp_path / "old-name"))     # the old name is not read
    assert datasets.ENV_CACHE_DIR == "WORKBENCH_CACHE_DIR"
    assert cache_dir() == tmp_path / "wheelfe"
    monkeypatch.delenv(datasets.ENV_CACHE_DIR)
    assert cache_dir().parts[-2:] == ("squeal-workbench", "wheelfe")
