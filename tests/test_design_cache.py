"""The designs' on-disk cache (ship_env.motion.designs: cache_dir, DesignCache._stored).

Banks and data vessels' models read back from disk must be the built ones, bit for bit;
corrupt files are rebuilt; writes are atomic and the directory stays bounded.
"""

from __future__ import annotations

import pickle
import threading

import numpy as np
import pytest

from ship_env.motion import MotionConfig, deck_motion
from ship_env.motion import designs
from ship_env.motion.designs import DesignCache, cache_dir


@pytest.fixture
def disk(tmp_path, monkeypatch):
    """An empty cache directory and an empty in-process cache (restored afterwards)."""
    monkeypatch.setenv("SHIP_ENV_CACHE_DIR", str(tmp_path))
    saved = DesignCache._cache.copy()
    DesignCache._cache.clear()
    yield tmp_path
    DesignCache._cache.clear()
    DesignCache._cache.update(saved)


def _bank_config() -> MotionConfig:
    return MotionConfig(vessel="dd963-papers", predictor="adaptive")


def _bank(config: MotionConfig):
    return DesignCache(config).bank(config.speed, config.heading)


def _arrays(obj) -> dict[str, np.ndarray]:
    return {k: v for k, v in vars(obj).items() if isinstance(v, np.ndarray)}


def test_cache_dir_setting(monkeypatch, tmp_path):
    monkeypatch.setenv("SHIP_ENV_CACHE_DIR", str(tmp_path))
    assert cache_dir() == tmp_path
    for off in ("", "off", "0", "none"):
        monkeypatch.setenv("SHIP_ENV_CACHE_DIR", off)
        assert cache_dir() is None
    monkeypatch.delenv("SHIP_ENV_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache_dir() == tmp_path / "ship-env"


def test_bank_read_back_is_the_built_bank(disk, monkeypatch):
    config = _bank_config()
    built = _bank(config)
    files = list(disk.glob("bank-v*.pkl"))
    assert len(files) == 1
    DesignCache._cache.clear()

    def fail(*args, **kwargs):
        raise AssertionError("the bank should come from disk")

    monkeypatch.setattr(DesignCache, "_build_bank", fail)
    loaded = _bank(config)
    assert loaded is not built
    a, b = _arrays(built), _arrays(loaded)
    assert a.keys() == b.keys() and a
    for name in a:
        assert np.array_equal(a[name], b[name]), name
        assert not b[name].flags.writeable
    x = loaded.start_state(np.ones((2, loaded._start_T.shape[1])))
    y = np.ones((2, loaded.n_measurements))
    np.testing.assert_array_equal(loaded.forecast(loaded.step(x, y))[0], built.forecast(built.step(x, y))[0])


def test_other_settings_other_files(disk):
    _bank(_bank_config())
    _bank(MotionConfig(vessel="dd963-papers", predictor="adaptive", horizons=(1.0, 2.0)))
    assert len(list(disk.glob("bank-v*.pkl"))) == 2


def test_corrupt_file_is_rebuilt(disk, monkeypatch):
    config = _bank_config()
    _bank(config)
    (path,) = disk.glob("bank-v*.pkl")
    path.write_bytes(b"not a pickle")
    DesignCache._cache.clear()
    calls = []
    build = DesignCache._build_bank
    monkeypatch.setattr(DesignCache, "_build_bank", lambda self, *a: calls.append(1) or build(self, *a))
    _bank(config)
    assert calls == [1]
    assert pickle.loads(path.read_bytes())["value"].n_designs == 145


def test_cache_off_writes_nothing(disk, monkeypatch):
    monkeypatch.setenv("SHIP_ENV_CACHE_DIR", "off")
    _bank(_bank_config())
    assert not list(disk.iterdir())


def test_store_is_atomic_and_bounded(disk, monkeypatch):
    monkeypatch.setitem(designs.DISK_CACHE_FILES, "model", 3)
    for i in range(5):
        designs._store(disk / f"model-v1-{i}.pkl", pickle.dumps(i), "model")
    assert sorted(p.name for p in disk.iterdir()) == ["model-v1-2.pkl", "model-v1-3.pkl", "model-v1-4.pkl"]
    # Writers racing on one file: it always holds one whole payload, no temporary file is left.
    target = disk / "bank-v1-race.pkl"
    payloads = [pickle.dumps(bytes([i]) * 200_000) for i in range(8)]
    threads = [threading.Thread(target=designs._store, args=(target, p, "bank")) for p in payloads]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert target.read_bytes() in payloads
    assert not list(disk.glob("*.tmp"))


def test_data_vessel_model_from_disk_gives_the_same_episode(disk):
    """The default vessel's model read back gives the same truth and forecasts as the built one."""
    config = MotionConfig(vessel="dd963")

    def run() -> np.ndarray:
        motion = deck_motion(config, 2)
        motion.reset([np.random.default_rng(i) for i in range(2)])
        out = []
        for _ in range(30):
            motion.step()
            out.append(np.concatenate([motion.true_now.ravel(), motion.forecast_mean.ravel()]))
        return np.array(out)

    built = run()
    assert list(disk.glob("model-v*.pkl")) and list(disk.glob("particulars-v*.pkl"))
    DesignCache._cache.clear()
    np.testing.assert_array_equal(run(), built)
