"""The wave field (truth="spectral"): variances, random and short-crested seas, calibration, worlds."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import ship_env  # noqa: F401  (registers the envs)
from ship_env.motion import MotionConfig, SeaRange, deck_motion, world_settings
from ship_env.motion.field import WaveFieldMotion
from ship_env.sea import SeaState, Spreading
from ship_env.vessels.response import response_table

PAPERS = "dd963-papers"


def rngs(seeds):
    return [np.random.default_rng(s) for s in seeds]


def within(actual: np.ndarray, expected: np.ndarray, rtol) -> None:
    """Per-quantity relative tolerances (z, vz, roll, pitch)."""
    ratio = np.asarray(actual) / np.asarray(expected)
    assert np.all(np.abs(ratio - 1.0) <= np.asarray(rtol)), (ratio.round(4), rtol)


def exact_std(cfg: MotionConfig, sea: SeaState, heading: float, speed: float,
              spreading: Spreading | None) -> np.ndarray:
    """(4,) std of the task quantities from the double integral of |H(w, b)|^2 S(w) D(b; w)."""
    from ship_env.motion.designs import point_names

    table = response_table(cfg.vessel, speed, cfg.point, point_names(), folded=False)
    omega = np.linspace(0.15, 3.0, 1500)
    S = sea.spectrum(omega)
    if spreading is None:
        H = table(omega, np.full_like(omega, heading))
        return np.sqrt(np.trapezoid(np.abs(H) ** 2 * S[:, None], omega, axis=0))
    theta = np.linspace(-np.pi, np.pi, 721)
    W, TH = np.meshgrid(omega, theta, indexing="ij")
    D = spreading.density(TH, W, sea.modal_frequency)
    H = table(W, np.mod(heading + np.degrees(TH), 360.0))
    inner = np.trapezoid(np.abs(H) ** 2 * D[..., None], theta, axis=1)
    return np.sqrt(np.trapezoid(inner * S[:, None], omega, axis=0))


@pytest.mark.parametrize("spreading", [None, Spreading("cos-2s", 10.0)])
def test_record_variance_equals_the_spectral_integral(spreading):
    """Long records of many envs: the realised variance of z, vz, roll, pitch is the
    integral of |H|^2 S (D) over frequency (and direction), within sampling error."""
    heading, speed = 150.0, 4.0
    cfg = MotionConfig(truth="spectral", vessel=PAPERS, predictor="oracle", heading=heading, speed=speed,
                       horizons=(1.0,), spreading=spreading)
    expected = exact_std(cfg, cfg.sea, heading, speed, spreading)
    # Component sets: sum |c|^2 / 2 estimates the integral without bias (stratified bins and
    # directions). Roll's band is narrow, so few components carry it: its scatter over envs
    # is ~25 % in variance; 96 envs make 1.3 % in std, 4 % is 3 of those.
    many = deck_motion(cfg, 96)
    many.reset(rngs(range(1000, 1096)))
    within(np.sqrt((many.motion_std**2).mean(axis=0)), expected, [0.02, 0.02, 0.04, 0.02])
    n = 24
    dm = deck_motion(cfg, n)
    assert isinstance(dm, WaveFieldMotion)
    dm.reset(rngs(range(n)))
    steps, sq = 3000, np.zeros(4)
    for _ in range(steps):
        dm.step()
        sq += (np.asarray(dm.true_now) ** 2).mean(axis=0)
    realised = np.sqrt(sq / steps)
    # 24 envs x 300 s of record: the records' own variance equals their components' ...
    np.testing.assert_allclose(realised, np.sqrt((dm.motion_std**2).mean(axis=0)), rtol=0.05)
    # ... and the integral, within the scatter of 24 envs' component sets (roll: ~5 %).
    within(realised, expected, [0.04, 0.04, 0.12, 0.04])


def test_short_crested_sea_rolls_a_ship_in_head_seas():
    """In head seas a long-crested sea has no roll moment; spreading brings roll."""
    kw = dict(truth="spectral", vessel=PAPERS, predictor="none", heading=180.0, speed=0.0, horizons=(1.0,))
    long_crested = deck_motion(MotionConfig(**kw), 4)
    short = deck_motion(MotionConfig(**kw, spreading=Spreading("cos-2s", 4.0)), 4)
    for dm in (long_crested, short):
        dm.reset(rngs(range(4)))
    assert np.all(long_crested.motion_std[:, 2] < 1e-6)
    assert np.all(short.motion_std[:, 2] > 1e-3)


def test_random_seas_each_env_its_own_and_reproducible():
    r = SeaRange(hs=(1.0, 6.0), peak_period=(6.0, 14.0), heading=(150.0, 150.0), speed=(3.0, 3.0),
                 gamma=(1.0, 5.0), swell_hs=(0.5, 2.0), swell_peak_period=(12.0, 18.0), swell_heading=(60.0, 120.0))
    cfg = MotionConfig(truth="spectral", vessel=PAPERS, sea_range=r, predictor="kalman", filter_design="nominal",
                       horizons=(1.0, 5.0))
    a, b = deck_motion(cfg, 6), deck_motion(cfg, 6)
    a.reset(rngs(range(6)))
    b.reset(rngs(range(6)))
    assert len(np.unique(a.sea_params[:, 0])) > 3
    assert np.all((a.sea_extra[:, 0] >= 1.0) & (a.sea_extra[:, 0] <= 5.0))
    assert np.all(np.isfinite(a.sea_extra[:, 1:]))
    for _ in range(50):
        a.step()
        b.step()
    np.testing.assert_array_equal(a.true_now, b.true_now)
    np.testing.assert_array_equal(a.forecast_mean, b.forecast_mean)


def coverage(cfg: MotionConfig, n: int, steps: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    dm = deck_motion(cfg, n)
    dm.reset(rngs(range(seed, seed + n)))
    in1 = in2 = 0.0
    for _ in range(steps):
        err = np.abs(dm.true_future - dm.forecast_mean)
        in1 = in1 + (err < dm.forecast_std).mean(axis=0)
        in2 = in2 + (err < 2.0 * dm.forecast_std).mean(axis=0)
        dm.step()
    return 100.0 * in1 / steps, 100.0 * in2 / steps


@pytest.mark.slow
def test_std_covers_in_the_ideal_world():
    """The ideal world (the model is the truth): the Riccati std's +-1 sd and +-2 sd intervals
    cover 68 +- 5 % and 95 +- 3 % of what follows, every quantity, every horizon."""
    from ship_env.studies.worlds import forecast_quality

    q = forecast_quality("ideal", 6, vessel="dd963", n_envs=16, steps=1500, seed=11)
    one = np.array(list(q["coverage_1sd"].values()))
    two = np.array(list(q["coverage_2sd"].values()))
    assert np.all(np.abs(one - 68.3) <= 5.0), one.round(1)
    assert np.all(np.abs(two - 95.4) <= 3.0), two.round(1)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="issue 11's coverage goal is not met in the realistic world yet: the "
                   "calibrated std covers 62-74 % (+-1 sd) and 91-92.5 % (+-2 sd) at worst: the errors' "
                   "tails are heavier than a Gaussian's (docs/tables/world_coverage.md); strict: passing "
                   "means the goal is met, update it")
def test_calibrated_std_covers_in_the_realistic_world():
    """The realistic world on the default vessel: the +-1 sd and +-2 sd intervals of every
    quantity at every horizon cover 68 +- 5 % and 95 +- 3 % of what follows."""
    from ship_env.studies.worlds import forecast_quality

    q = forecast_quality("realistic", 6, vessel="dd963", n_envs=16, steps=1500, seed=11)
    one = np.array(list(q["coverage_1sd"].values()))
    two = np.array(list(q["coverage_2sd"].values()))
    assert np.all(np.abs(one - 68.3) <= 5.0), one.round(1)
    assert np.all(np.abs(two - 95.4) <= 3.0), two.round(1)


def test_uncalibrated_std_is_overconfident_on_the_wave_field():
    """Without calibration the model's std undercovers the papers' model on its own exact
    response (its sea filter is much broader than the spectrum): what calibration is for."""
    kw = dict(truth="spectral", vessel=PAPERS, horizons=(2.0, 5.0), predictor="kalman", filter_design="nominal",
              sea=SeaState.from_code(6))
    raw, _ = coverage(MotionConfig(**kw), n=8, steps=800)
    calibrated, _ = coverage(MotionConfig(**kw, calibrate=True), n=8, steps=800)
    assert np.all(raw < 50.0), raw.round(1)
    assert np.all(np.abs(calibrated - 68.3) < np.abs(raw - 68.3)), (raw.round(1), calibrated.round(1))


# ------------------------------------------------------------------ the world keyword
def test_env_worlds_and_their_defaults():
    realistic = gym.make("ShipLanding-v0", world="realistic", filter_design="nominal")
    _, info = realistic.reset(seed=0)
    cfg = realistic.unwrapped.config
    assert (cfg.world, cfg.truth, cfg.calibrate, cfg.vibration) == ("realistic", "spectral", True, True)
    assert cfg.spreading == world_settings("realistic")["spreading"]
    default = gym.make("ShipLanding-v0", world="realistic").unwrapped.config
    assert (default.filter_design, default.predictor) == ("estimated", "wiener")
    ideal = gym.make("ShipLanding-v0").unwrapped.config
    assert (ideal.world, ideal.truth, ideal.predictor) == ("ideal", "state-space", "kalman")
    # Explicit keywords override parts of the world.
    mixed = gym.make("ShipLanding-v0", world="realistic", filter_design="nominal", spreading="long-crested")
    assert (mixed.unwrapped.config.filter_design, mixed.unwrapped.config.spreading) == ("nominal", None)
    vec = gym.make_vec("ShipLanding-v0", num_envs=2, vectorization_mode="vector_entry_point",
                       world="realistic", filter_design="nominal")
    assert vec.unwrapped.task.config.world == "realistic"


@pytest.mark.parametrize("kwargs, name", [
    (dict(world="real"), "world"),
    (dict(spreading="wide"), "spreading"),
    (dict(spreading=-1.0), "spreading"),
    (dict(calibrate="yes"), "calibrate"),
    (dict(swell_hs=1.0), "swell_peak_period"),
    (dict(world="ideal", spreading=10.0), "spreading"),
])
def test_bad_world_keywords_are_named(kwargs, name):
    with pytest.raises((ValueError, TypeError), match=name):
        gym.make("ShipLanding-v0", **kwargs)
