"""The per-sea designs of the motion core: truth, filter, start and warm-up matrices, cached.

Everything that does not change during an episode is built here once per sea (the
vessel model with the task point's outputs, the fused truth step, the steady-state
Kalman filter with its forecast matrix, the joint stationary start) and kept in a
per-process LRU cache (:class:`DesignCache`), so a reset in a sea seen before costs
only a draw. What costs seconds to build -- the adaptive banks (dd963's 145 designs: 20 s,
the realistic world's first env) and data vessels' models (their least-squares sea
filter: ~1 s a sea) -- is also kept on disk (:func:`cache_dir`, keyed by the config,
the sea and :func:`source_digest`), so a later process reads it in milliseconds.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import pickle
import tempfile
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np
import scipy.linalg

from predictors import SteadyStateKalman
from ship_env.motion.bank import FilterSetup, bank_predictor, sea_grid
from ship_env.motion.config import MotionConfig
from ship_env.sea import SeaState
from ship_env.simulate import MeasurementModel, StateSpaceTruth
from ship_env.statespace import LinearModel, psd_factor
from ship_env.vessels.dd963 import six_dof_model
from ship_env.vessels.presets import vessel_model
from ship_env.vessels.relative import relative_motion_model

#: Name given to the task point's outputs in the vessel model ("point_z", "point_vz").
_POINT = "point"
#: Cache entries kept per process (about 5 per sea -- vessel, model, truth, filter, start
#: -- ~0.1 MB a sea): ~400 seas of a range's grid revisit for free, and a long random run
#: cannot grow memory without bound.
_CACHE_SIZE = 2048
#: Measurement-noise variance factor the *filter* assumes when noise_scale = 0. A
#: Kalman filter needs R > 0; 1e-8 of the nominal variance (1e-4 of the std) is far
#: below any physical sensor yet keeps the Riccati equation well conditioned.
_R_FLOOR = 1e-8
#: Spectral truth: the filter is warmed up on past measurements until the forecast error
#: left from its zero start is below this fraction of the steady forecast std (adds
#: 1e-4 in variance), or for at most _WARMUP_MAX steps.
_WARMUP_TOL = 1e-2
_WARMUP_MAX = 5000

#: Version of the on-disk cache's files: part of their names and keys.
DISK_CACHE_VERSION = 1
#: Files of each kind kept in the cache directory: adaptive banks ("bank", ~5 MB each: dd963's
#: 145 designs 4.6 MB), data vessels' reduced models ("model", 10-70 KB each) and their
#: particulars (< 1 KB): at most ~300 MB in all.
DISK_CACHE_FILES = {"bank": 32, "model": 2048, "particulars": 64}


def cache_dir() -> Path | None:
    """Where built adaptive banks are kept across processes: ``$SHIP_ENV_CACHE_DIR`` if set
    ("" or "off" turns the disk cache off), else ``$XDG_CACHE_HOME/ship-env`` (default
    ``~/.cache/ship-env``). The files are pickles, read back with ``pickle.load``: point it
    only at a directory no one else can write."""
    value = os.environ.get("SHIP_ENV_CACHE_DIR")
    if value is not None:
        return None if value.strip().lower() in ("", "0", "off", "none") else Path(value)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "ship-env"


_SOURCE_DIGEST: list[str] = []


#: What builds designs (paths under the repository's packages; directories recursively):
#: the code of the motion layer's designs, the sea, the vessels and their data, the
#: filters. Edited or upgraded, they change :func:`source_digest` and so every disk-cache key.
_DESIGN_SOURCES = ("ship_env/motion/designs.py", "ship_env/motion/bank.py", "ship_env/motion/config.py",
                   "ship_env/checks.py", "ship_env/files.py", "ship_env/simulate.py", "ship_env/statespace.py",
                   "ship_env/sea", "ship_env/vessels", "ship_env/data",
                   "predictors/_checks.py", "predictors/_grid.py", "predictors/adaptive.py", "predictors/discretize.py",
                   "predictors/forecast.py", "predictors/kalman.py", "predictors/modal.py")


def source_digest() -> str:
    """SHA-256 of the code and data that build designs (:data:`_DESIGN_SOURCES`, by name and
    content; computed once per process, ~10 ms)."""
    if not _SOURCE_DIGEST:
        import predictors

        roots = {"ship_env": Path(__file__).resolve().parents[1],
                 "predictors": Path(predictors.__file__).resolve().parent}
        digest = hashlib.sha256()
        for source in _DESIGN_SOURCES:
            package, _, rest = source.partition("/")
            path = roots[package] / rest
            files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
            for file in files:
                if file.suffix in (".pyc",) or "__pycache__" in file.parts or not file.exists():
                    continue
                digest.update(f"{package}/{file.relative_to(roots[package])}".encode())
                digest.update(file.read_bytes())
        _SOURCE_DIGEST.append(digest.hexdigest())
    return _SOURCE_DIGEST[0]


def _store(path: Path, data: bytes, kind: str) -> None:
    """Write ``data`` to ``path`` atomically (temporary file, fsync, os.replace); trim the
    directory to DISK_CACHE_FILES[kind] files of the kind. Errors (read-only, full disk) are ignored: the
    cache is an optimisation."""
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
        tmp = None
        files = sorted(path.parent.glob(f"{kind}-v*.pkl"), key=lambda p: p.stat().st_mtime)
        for old in files[:-DISK_CACHE_FILES[kind]]:
            old.unlink(missing_ok=True)
    except OSError:
        pass
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


# ================================================================ sea models
def _vessel_model(sea: SeaState, speed: float, heading: float, config: MotionConfig) -> Any:
    """The vessel model in this sea with the task point's outputs ("point_z", "point_vz") added.

    hook_on "fixed": the config's vessel (:mod:`ship_env.vessels.presets`); for
    "dd963-papers" the DD-963 six-DOF model with ``minimal=True`` (the same transfer
    function with shared low-pass poles: 21 states instead of 25 in bow seas, so every
    per-step product is ~30 % smaller). "semisub": ship and rig in one sea, the point's
    outputs relative to the hook (vessels.relative; 0.7-4 s to build, hence the cache).
    """
    x, y = config.point
    if config.hook_on == "semisub":
        rig_heading = heading if config.rig_heading is None else config.rig_heading
        return relative_motion_model(sea, rig_heading, ship_heading=heading, hook=config.hook_point,
                                     spot=(x, y), ship_speed=speed, name=_POINT)
    if config.vessel == "dd963-papers":
        return six_dof_model(sea, speed, heading, minimal=True).with_deck_point(x, y, _POINT)
    return vessel_model(config.vessel, sea, speed, heading).with_deck_point(x, y, _POINT)


def point_names() -> tuple[str, ...]:
    """Vessel outputs behind DeckMotion.QUANTITIES (z, vz at the point, roll, pitch)."""
    return (f"{_POINT}_z", f"{_POINT}_vz", "roll", "pitch")


#: The wave field's bank (filter_design "estimated"): fewer designs than the state-space
#: adaptive bank's 5 x 29, because each design there runs the three-sector model
#: (:data:`SPREAD_SECTORS`, 3x the states): heights x modal frequencies.
WAVE_FIELD_BANK = {"hs_levels": 3, "size": 11}
#: The filter's model of a short-crested sea: independent long-crested seas from the mean
#: direction and these offsets, deg, each with the share of the variance the spreading
#: puts in its sector (:func:`sector_weights`). Several sectors let the filter explain roll,
#: heave and pitch that are not the coherent response of one wave train. The DD-963's deck
#: forecast error in sea state 6, Mitsuyasu s_max = 10, the true sea known (z at 0.5 / 2 /
#: 5 s, % of the motion): one direction 49 / 83 / 332; +-15 deg 21 / 38 / 80; +-25 deg
#: 14 / 30 / 63; +-40 deg 12 / 28 / 55; +-55 deg 11 / 26 / 52; five sectors (+-30, +-60)
#: 10 / 25 / 45 at 1.6x the states; long-crested truth 2 / 5 / 30. Wider sectors forecast
#: better but the landing did not gain: with +-55 deg the realistic-world predictive agent
#: closed 100 / 75 / 22 / -9 % of the gap in SS4-7 against +-25 deg's 100 / 83 / 39 / -16 %
#: (60 episodes each: within sampling error), so +-25 deg stays until that is understood.
SPREAD_SECTORS = (-25.0, 0.0, 25.0)


def sector_weights(spreading: Any, modal_frequency: float) -> np.ndarray:
    """(K,) variance share of each sector of :data:`SPREAD_SECTORS` (boundaries halfway between
    them, the outer ones reaching +-180 deg), from the spreading at the modal frequency."""
    mids = np.radians(0.5 * (np.asarray(SPREAD_SECTORS[1:]) + np.asarray(SPREAD_SECTORS[:-1])))
    edges = np.concatenate([[-np.pi], mids, [np.pi]])
    cdf = spreading.cdf(edges, modal_frequency, modal_frequency)
    return np.diff(cdf)


def _scaled_sea(sea: SeaState, factor: float) -> SeaState:
    """The sea with every height times ``factor`` (variance times factor^2)."""
    swell = None if sea.swell_hs is None else sea.swell_hs * factor
    return dataclasses.replace(sea, hs=sea.hs * factor, swell_hs=swell)


def _sum_outputs(models: Sequence[LinearModel]) -> LinearModel:
    """Models driven by independent inputs, their outputs summed (block-diagonal states)."""
    A = scipy.linalg.block_diag(*[m.A for m in models])
    B = scipy.linalg.block_diag(*[m.B for m in models])
    C = np.hstack([m.C for m in models])
    states = tuple(f"s{k}_{name}" for k, m in enumerate(models) for name in m.state_names)
    inputs = tuple(f"s{k}_{name}" for k, m in enumerate(models) for name in m.input_names)
    return LinearModel(A, B, C, None, states, inputs, models[0].output_names)


def _reduce(model: LinearModel, outputs: Sequence[str]) -> LinearModel:
    """Keep only the states that the named outputs depend on, with those outputs.

    Why: sway and yaw have no restoring force, so their positions are integrators with
    no stationary distribution; nothing the task reads depends on them, and dropping
    them (and any other state no kept state or output reads) makes the model stable
    and smaller. Exact: a dropped state never feeds a kept one.
    """
    C = model.output_matrix(outputs)
    need = np.any(C != 0.0, axis=0)
    while True:
        grown = need | np.any(model.A[need] != 0.0, axis=0)
        if np.array_equal(grown, need):
            break
        need = grown
    keep = np.flatnonzero(need)
    names = tuple(model.state_names[i] for i in keep)
    return LinearModel(model.A[np.ix_(keep, keep)], model.B[keep], C[:, keep], None,
                       names, model.input_names, tuple(outputs))


@dataclass(frozen=True, eq=False)
class TruthDesign:
    """Precomputed state-space truth of one sea (n states, q = 4 + m outputs, r + m normals a step).

    ``[x', outputs'] = x @ T + e @ E = [e, x] @ TE`` with e the step's standard normals
    (truth noise first, sensor noise last): outputs are the four quantities and the
    noisy measurements at the new time. TE fuses noise and dynamics into one product.
    """

    model: LinearModel
    T: np.ndarray          # (n, n + q)
    E: np.ndarray          # (r + m, n + q)
    init: np.ndarray       # (n + m, n + q): [z_x, z_v] -> [x, outputs] for a stationary start
    P: np.ndarray          # (n, n) stationary covariance
    Ad: np.ndarray
    Qd: np.ndarray
    H: np.ndarray          # (m, n) true measurement matrix
    R: np.ndarray          # (m, m) true sensor-noise covariance
    motion_std: np.ndarray  # (4,)
    r: int                 # truth noise dimension (rank of Qd kept)
    TE: np.ndarray         # (r + m + n, n + q): [E; T]


@dataclass(frozen=True, eq=False)
class FilterDesign:
    """Precomputed steady-state filter and forecasts of one design sea (nf states, m, H)."""

    K_big: np.ndarray      # (m + nf, nf + 4H): [y, x_post] -> [x_post', forecast']
    F: np.ndarray          # (nf, 4H): x_post -> forecast
    std: np.ndarray        # (H, 4) forecast-error std from the Riccati covariance
    K: np.ndarray          # (nf, m)
    closed_loop: np.ndarray  # (nf, nf)
    P_post: np.ndarray


@dataclass(frozen=True, eq=False)
class StartDesign:
    """Stationary joint start of (truth, estimate): [z_x, z_v, z_e] -> [x, x_hat, outputs].

    The truth's rows (z_x, z_v) are the truth alone's (``TruthDesign.init``): the estimate enters
    only through its own normals z_e and its conditional dependence on z_x, so a seed gives
    the same sea record whatever the predictor.
    """

    init: np.ndarray       # (n + m + nf, n + nf + q)


class DesignCache:
    """The config fields every sea model depends on, and the per-process model cache."""

    _cache: "OrderedDict[tuple, object]" = OrderedDict()

    def __init__(self, config: MotionConfig) -> None:
        self.config = config
        self.key = (config.vessel, config.dt, config.point, config.measured, config.noise_scale,
                    config.horizons, config.predictor, config.hook_on, config.hook_point, config.rig_heading,
                    config.spreading)
        self.outputs = point_names() + config.model_measured
        base = MeasurementModel(config.measured, dt=config.dt).noise_covariance(config.dt)
        self.R_true = config.noise_scale**2 * base
        self.R_filter = max(config.noise_scale**2, _R_FLOOR) * base

    def _cached(self, kind: str, key: tuple, build: Callable[[], object]) -> Any:
        full = (kind, self.key, key)
        cache = DesignCache._cache
        hit = cache.get(full)
        if hit is not None:
            cache.move_to_end(full)
            return hit
        value = build()
        cache[full] = value
        if len(cache) > _CACHE_SIZE:
            cache.popitem(last=False)
        return value

    def vessel(self, sea_key: tuple) -> Any:
        """The vessel model (with the task point's outputs) in this (sea, speed, heading)."""
        sea, speed, heading = sea_key
        return self._cached("vessel", sea_key, lambda: _vessel_model(sea, speed, heading, self.config))

    def particulars(self, sea_key: tuple) -> Any:
        """The ship's particulars (the vessel model's in this sea), through the disk cache for a
        data vessel: checking the task point needs them, and building the model costs ~1 s."""
        build = lambda: self.vessel(sea_key).particulars  # noqa: E731
        if self.config.vessel in ("dd963-papers", "semisub") or self.config.hook_on != "fixed":
            return self._cached("particulars", sea_key, build)
        sea, speed, heading = sea_key
        return self._cached("particulars", sea_key, lambda: self._stored(
            "particulars", (repr(sea), float(speed), float(heading)), build))

    def model(self, sea_key: tuple) -> LinearModel:
        """The reduced model the truth and filter run in this sea: long-crested, or with the
        config's spreading the sum of long-crested seas from :data:`SPREAD_SECTORS`."""
        spreading = self.config.spreading
        if spreading is None:
            build = lambda: _reduce(self.vessel(sea_key).linear, self.outputs)  # noqa: E731
            return self._cached("model", sea_key, lambda: self._stored_model(sea_key, build))

        def build() -> LinearModel:
            sea, speed, heading = sea_key
            parts = []
            for offset, weight in zip(SPREAD_SECTORS, sector_weights(spreading, sea.modal_frequency)):
                part = _scaled_sea(sea, float(np.sqrt(weight)))
                key = (part, speed, float((heading + offset) % 360.0))
                parts.append(_reduce(self.vessel(key).linear, self.outputs))
            return _sum_outputs(parts)

        return self._cached("model", sea_key, lambda: self._stored_model(sea_key, build))

    def _stored_model(self, sea_key: tuple, build: Callable[[], LinearModel]) -> LinearModel:
        """A data vessel's model through the disk cache (its sea filter's least-squares fit costs
        ~1 s a sea); the papers' model and the semi-submersible are built (tens of ms)."""
        if self.config.vessel in ("dd963-papers", "semisub") or self.config.hook_on != "fixed":
            return build()
        sea, speed, heading = sea_key
        return self._stored("model", (repr(sea), float(speed), float(heading)), build)

    def truth(self, sea_key: tuple) -> TruthDesign:
        return self._cached("truth", sea_key, lambda: self._build_truth(self.model(sea_key)))

    def filter(self, sea_key: tuple) -> FilterDesign:
        return self._cached("filter", sea_key, lambda: self._build_filter(self.truth(sea_key)))

    def start(self, truth_key: tuple, filter_key: tuple) -> StartDesign:
        # The closed form needs the filter to be the truth's optimal one: same model, same R.
        matched = truth_key == filter_key and np.array_equal(self.R_true, self.R_filter)
        return self._cached("start", (truth_key, filter_key), lambda: self._build_start(
            self.truth(truth_key), self.filter(filter_key), matched))

    def bank(self, speed: float, heading: float) -> Any:
        """predictor="adaptive": the AdaptivePredictor around nominal_sea at this speed (m/s)
        and heading (deg), on this config's model (point, measured, horizons, dt; cached)."""
        return self._cached("bank", (self.config.nominal_sea, speed, heading),
                            lambda: self._stored("bank", (self.config.truth, repr(self.config.nominal_sea),
                                                          float(speed), float(heading)),
                                                 lambda: self._build_bank(speed, heading)))

    def _stored(self, kind: str, key: tuple, build: Callable[[], Any]) -> Any:
        """``build()`` through the on-disk cache (:func:`cache_dir`): read if stored, else built and stored.

        The file is named by a hash of everything that determines the value: this
        config's fields the designs read (``self.key``), ``key``, and :func:`source_digest`
        (the package's code and data, so an edit or an upgrade never reads a stale value);
        its payload repeats the key, checked on load. Writes are atomic (a temporary file
        in the same directory, then ``os.replace``): two processes building the same value
        at once each write a whole file and the last one wins; readers never see a partial
        one. A file that cannot be read (corrupt, another Python's pickle) is rebuilt; a
        directory that cannot be written costs only the build. At most
        :data:`DISK_CACHE_FILES` files of a kind are kept (oldest removed)."""
        directory = cache_dir()
        if directory is None:
            return build()
        vessel = self.config.vessel
        if Path(vessel).suffix in (".json", ".mat") and Path(vessel).is_file():  # a file: by its content
            vessel = (str(Path(vessel).resolve()), hashlib.sha256(Path(vessel).read_bytes()).hexdigest())
        full = repr((DISK_CACHE_VERSION, kind, vessel, self.key, key, source_digest()))
        path = directory / f"{kind}-v{DISK_CACHE_VERSION}-{hashlib.sha256(full.encode()).hexdigest()[:32]}.pkl"
        try:
            with open(path, "rb") as handle:
                payload = pickle.load(handle)
            if isinstance(payload, dict) and payload.get("key") == full:
                value = payload["value"]
                for item in vars(value).values():
                    if isinstance(item, np.ndarray):
                        item.setflags(write=False)
                return value
        except FileNotFoundError:
            pass
        except Exception:  # noqa: BLE001  (corrupt, truncated by a crash, another version's): rebuilt
            pass
        value = build()
        _store(path, pickle.dumps({"key": full, "value": value}, protocol=pickle.HIGHEST_PROTOCOL), kind)
        return value

    def _build_bank(self, speed: float, heading: float) -> Any:
        """The envs' bank: a 2-D grid of significant heights x modal frequencies around the
        nominal sea (:func:`ship_env.motion.bank.sea_grid`: 5 heights covering sea states 3-8
        from a nominal 5, x 29 modal frequencies 0.5-2x the nominal's = 145 designs).

        One vessel model per modal frequency (cached like every sea's model); the other
        heights are the same model with its noise scaled (exact here, checked once per
        bank: :func:`ship_env.motion.bank.design_bank`), so a height costs one Riccati
        solve. Build time (first call; default speed and heading, one shared core,
        OPENBLAS_NUM_THREADS=1): "dd963" 10 s (29 data-vessel models, each a
        least-squares sea-filter fit: ~85 % of it; the 13-design 1-D bank took 4 s),
        "dd963-papers" 0.9 s. (With OpenBLAS's default threads on 2 busy cores the
        small-matrix solves ran 5x slower.) Nothing is built again for another bank
        of the same nominal sea, speed and heading in the process (cached).
        """
        cfg = self.config
        setup = FilterSetup("deck-point", cfg.measured, noise=max(cfg.noise_scale, float(np.sqrt(_R_FLOOR))),
                      horizons=cfg.horizons, dt=cfg.dt, outputs=point_names())
        nominal = self.model((cfg.nominal_sea, speed, heading)).state_names

        def model_for(sea: SeaState) -> LinearModel:
            model = self.model((sea, speed, heading))
            if model.state_names != nominal:  # DeckMotion copies the nominal estimate into every design
                raise RuntimeError("the adaptive bank's designs do not share one state vector (the vessel's "
                                   f"model in {sea} has other states than in the nominal sea)")
            return model

        levels = WAVE_FIELD_BANK if cfg.truth == "spectral" else {}
        hs, wm = sea_grid(cfg.nominal_sea, **levels)
        return bank_predictor(setup, cfg.nominal_sea, speed, heading, grid=wm, significant_heights=hs,
                              model_for=model_for, upcrossing=False)

    def warmup(self, filter_key: tuple) -> int:
        """Steps of filtering after which a zero start no longer shows in the forecasts.

        The forecast error left from starting at x = 0 is F' CL^W x(-W), x ~ N(0, P): W is
        the first multiple of 50 where its std is below _WARMUP_TOL of the steady one.
        """
        def build() -> int:
            filt, truth = self.filter(filter_key), self.truth(filter_key)
            A = psd_factor(truth.P)
            ref = filt.std.reshape(-1)
            for W in range(0, _WARMUP_MAX + 1, 50):
                left = np.sqrt(((filt.F.T @ A) ** 2).sum(axis=1))
                if np.all(left <= _WARMUP_TOL * ref):
                    return W
                for _ in range(50):
                    A = filt.closed_loop @ A
            return _WARMUP_MAX

        return self._cached("warmup", filter_key, build)

    # ------------------------------------------------------------- builders
    def _build_truth(self, model: LinearModel) -> TruthDesign:
        dt = self.config.dt
        # Low-rank noise (simulate's default): a cascade driven by one white noise has a
        # numerically rank-deficient Qd, so r << n normals per step reproduce the stationary
        # variances to 1e-6 -- the largest saving at large N. r depends only on the sea, so
        # an env's draws never depend on the batch it is in.
        sim = StateSpaceTruth(model, dt, 1)
        n, m = model.n_states, len(self.config.measured)
        G = model.C                                   # (q, n): quantities then measurements
        q = G.shape[0]
        Lr = psd_factor(self.R_true) if np.any(self.R_true) else np.zeros((m, m))
        T = np.hstack([sim.Ad.T, sim.Ad.T @ G.T])
        r = sim.L.shape[1]
        E = np.zeros((r + m, n + q))
        E[:r, :n] = sim.L.T
        E[:r, n:] = sim.L.T @ G.T
        E[r:, n + 4:] = Lr.T                          # sensor noise on the measured columns only
        init = np.zeros((n + m, n + q))
        S = sim.stationary_factor
        init[:n, :n] = S.T
        init[:n, n:] = S.T @ G.T
        init[n:, n + 4:] = Lr.T
        P = sim.stationary_covariance
        Qd = sim.L @ sim.L.T                          # the covariance the truth really has
        motion_std = np.sqrt(np.clip(np.einsum("in,nk,ik->i", G[:4], P, G[:4]), 0.0, None))
        return TruthDesign(model, frozen(T), frozen(E), frozen(init), P, sim.Ad, Qd, G[4:].copy(),
                      self.R_true, frozen(motion_std), r, frozen(np.vstack([E, T])))

    def _build_filter(self, design: TruthDesign) -> FilterDesign:
        """Steady-state filter and forecasts for a design model (its exact discretization)."""
        C = design.model.C
        kf = SteadyStateKalman(design.Ad, design.Qd, C[4:], self.R_filter)
        F, std = forecast_matrices(design.Ad, design.Qd, C[:4], self.config.horizon_steps, kf.P_post)
        # [y, x_post] @ K_big = [x_post', x_post' @ F]: update and forecast in one matmul.
        upd = np.vstack([kf.K.T, kf.closed_loop.T])    # (m + nf, nf)
        K_big = np.hstack([upd, upd @ F])
        return FilterDesign(frozen(K_big), frozen(F), frozen(std), kf.K, kf.closed_loop, kf.P_post)

    def _build_start(self, truth: TruthDesign, filt: FilterDesign, matched: bool) -> StartDesign:
        """Joint stationary covariance of (x, x_post) for this truth and this filter.

        x_{k+1} = Ad x_k + w_k; x_post_{k+1} = CL x_post_k + K (H x_{k+1} + v_{k+1}).
        Drawing (x, x_post) from it starts the episode with the filter exactly in steady
        state, also when it was designed for another sea. For the optimal (matched)
        filter it is known in closed form: the estimate is uncorrelated with its error,
        so cov(x_post) = cov(x, x_post) = P - P_post. (Drawing x_post = x + e with e
        independent of x instead would give the estimate P + P_post of variance.)
        """
        n, nf, m = truth.Ad.shape[0], filt.closed_loop.shape[0], truth.H.shape[0]
        q = 4 + m
        if matched:
            D = truth.P - filt.P_post
            J = np.block([[truth.P, D], [D, D]])
        else:
            KH = filt.K @ truth.H
            A = np.block([[truth.Ad, np.zeros((n, nf))], [KH @ truth.Ad, filt.closed_loop]])
            B = np.block([[np.eye(n), np.zeros((n, m))], [KH, filt.K]])
            W = scipy.linalg.block_diag(truth.Qd, truth.R)
            J = scipy.linalg.solve_discrete_lyapunov(A, B @ W @ B.T)
        # Truth first: x = S z_x with the truth's own factor S (what every predictor draws),
        # then the estimate's law given the truth, x_hat = C z_x + S_e z_e, with C S' = J_ex
        # (cov(x_hat, x)) and S_e S_e' = J_ee - C C' (the conditional covariance): the same
        # joint distribution as factoring J at once, but the truth's draw does not depend
        # on whether (or which) estimate is drawn after it.
        J = 0.5 * (J + J.T)
        S = truth.init[:n, :n].T                       # (n, n): x = S z_x
        C = np.linalg.lstsq(S, J[n:, :n].T, rcond=None)[0].T   # (nf, n)
        S_e = psd_factor(J[n:, n:] - C @ C.T)         # (nf, nf)
        init = np.zeros((n + m + nf, n + nf + q))
        init[:n + m, :n] = truth.init[:, :n]           # [z_x, z_v] -> x
        init[:n + m, n + nf:] = truth.init[:, n:]      # [z_x, z_v] -> outputs (with sensor noise)
        init[:n, n:n + nf] = C.T
        init[n + m:, n:n + nf] = S_e.T
        return StartDesign(frozen(init))


def forecast_matrices(Ad: np.ndarray, Qd: np.ndarray, C: np.ndarray, steps: Sequence[int],
               P_post: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forecast matrix (n, k H) and error std (H, k) of outputs C (k, n) ``steps`` ahead.

    The horizons are whole steps, so e^{A T} = Ad^h and the noise integral is
    Q_h = sum_{j<h} Ad^j Qd Ad'^j: a recursion on the one exact discretization, instead
    of one matrix exponential per horizon (10x cheaper per sea). Same numbers as
    predictors.Forecaster (tests compare them): P(T) = Ad^h P_post Ad'^h + Q_h.
    """
    n, k = Ad.shape[0], C.shape[0]
    rows, var = [], []
    Phi, Q = np.eye(n), np.zeros((n, n))
    wanted = set(steps)
    for h in range(1, max(steps) + 1):
        Phi = Ad @ Phi
        Q = Ad @ Q @ Ad.T + Qd
        if h in wanted:
            CPhi = C @ Phi
            rows.append(CPhi)
            var.append(np.einsum("kn,nm,km->k", CPhi, P_post, CPhi) + np.einsum("kn,nm,km->k", C, Q, C))
    F = np.concatenate(rows, axis=0).T                 # columns (horizon, quantity), row-major
    return np.ascontiguousarray(F), np.sqrt(np.clip(np.array(var), 0.0, None)).reshape(len(steps), k)


def frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
    a.setflags(write=False)
    return a
