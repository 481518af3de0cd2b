"""Environment throughput against Gymnasium's own envs, measured in the same run.

Absolute steps per second on a shared machine are noise; the ratio to a
reference measured minutes apart in the same process is not. This script times

* the single env (``gymnasium.make("ShipLanding-v0")``, with its standard
  wrappers) for each predictor mode, against ``Pendulum-v1`` and ``CartPole-v1``;
* the batched env (``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``)
  at N = 1, 64, 256, 1024, 4096, against Gymnasium's ``CartPoleVectorEnv`` at the same N;
* how step cost grows with the number of forecast horizons, the time to build a
  model and its filter (Riccati solution included), and memory per batched env;
* where users run (issue 14): episodes that end (an agent that commits at once, ~50-step
  episodes) against holding at N = 1024; random seas with those episode ends against the
  fixed sea at N = 1, 64 (default vessel; its first reset builds one model a sea, ~1 s
  each) and 1, 64, 256, 1024 ("dd963-papers"); the realistic world's make and reset, its
  rate against the ideal world's (fixed and random seas), its estimated-sea predictor's
  step against one filter's; memory per env of each setting and the design cache's size.
  The slow settings run for at most 20 s each (``budget_rate``).

Usage::

    python benchmarks/throughput.py            # full run (15-30 minutes: the random seas' first resets)
    python benchmarks/throughput.py --quick    # a few seconds; CI runs this to prove it works
    python benchmarks/throughput.py --json     # one JSON object on stdout

BLAS threads: the issue's targets are "on one core", and on a loaded machine
OpenBLAS's worker threads made the N = 1024 step 2.4x slower, so the measurement runs
with ``--blas-threads`` (default 1) BLAS threads. The script sets
``OPENBLAS_NUM_THREADS``, ``OMP_NUM_THREADS``, ``MKL_NUM_THREADS`` and
``BLIS_NUM_THREADS`` before numpy is imported (BLAS libraries read them when they
load); if numpy was already loaded with other settings (the script imported as a
module) it re-executes itself with them set; threadpoolctl, when installed, also
limits every loaded BLAS at run time. The table reports the thread count each loaded
OpenBLAS says it uses (read through its ``*_get_num_threads`` symbol), and the
autoreset mode of the batched envs.

Each timing is the best of ``--repeats`` runs (the minimum is the least disturbed by
other load). Actions are fixed arrays drawn up front: "hold" for the landing env (the
episode then ends by truncation after 60 s, so resets are included at their natural
rate) and uniform random actions for the references.
"""

from __future__ import annotations

import os
import sys

_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS")


def _requested_blas_threads(argv: list[str]) -> str:
    """The --blas-threads value from argv (read before argparse: it must precede numpy's import)."""
    for j, arg in enumerate(argv):
        if arg == "--blas-threads" and j + 1 < len(argv):
            return argv[j + 1]
        if arg.startswith("--blas-threads="):
            return arg.split("=", 1)[1]
    return "1"


_NUMPY_WAS_LOADED = "numpy" in sys.modules
if __name__ == "__main__" and not _NUMPY_WAS_LOADED:
    for _var in _THREAD_VARS:
        os.environ[_var] = _requested_blas_threads(sys.argv[1:])

import argparse  # noqa: E402
import ctypes  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402
from typing import Callable  # noqa: E402

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import ship_env  # noqa: F401, E402  (registers the envs)

BATCH_SIZES = (1, 64, 256, 1024, 4096)
PREDICTORS = ("kalman", "none", "oracle")
#: The landing env's action "commit at once" (Discrete 1): every episode ends at touchdown,
#: about 50 steps after its reset, so resets come at the rate a trained agent makes them.
COMMIT = "commit"
#: The issue's random seas (issue 14): each env its own sea every episode.
RANDOM_SEAS = {"hs": (1.0, 6.0), "peak_period": (6.0, 14.0), "heading": (90.0, 180.0), "speed": (0.0, 8.0)}
#: The realistic world's random seas: its filter needs one heading and speed for the batch.
REALISTIC_SEAS = {"hs": (1.0, 6.0), "peak_period": (6.0, 14.0)}
RANDOM_SIZES = (1, 64, 256, 1024)


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as handle:
            for line in handle:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def blas_threads() -> str:
    """Threads each loaded OpenBLAS uses, e.g. "1" or "1, 1" (numpy's and scipy's), else the env setting."""
    counts = []
    try:
        with open("/proc/self/maps") as handle:
            paths = sorted({line.split()[-1] for line in handle if "openblas" in line.lower() and "/" in line})
    except OSError:
        paths = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for symbol in ("openblas_get_num_threads", "openblas_get_num_threads64_",
                       "scipy_openblas_get_num_threads64_", "scipy_openblas_get_num_threads"):
            if hasattr(lib, symbol):
                counts.append(str(getattr(lib, symbol)()))
                break
    if counts:
        return ", ".join(counts)
    return f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')} (not verified)"


def _limit_blas(threads: int):
    """threadpoolctl's limit on every loaded BLAS when it is installed (not a dependency), else None."""
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return None
    return threadpool_limits(limits=threads, user_api="blas")


def best_rate(run: Callable[[], int], repeats: int) -> float:
    """Steps per second of ``run`` (which returns how many env-steps it made), best of ``repeats``."""
    best = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        steps = run()
        elapsed = time.perf_counter() - start
        best = max(best, steps / elapsed)
    return best


def single_env_rate(env_id: str, steps: int, repeats: int, actions: np.ndarray | None = None, **kwargs) -> float:
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    env.action_space.seed(0)
    if actions is None:
        actions = [env.action_space.sample() for _ in range(steps)]

    def run() -> int:
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return len(actions)

    run()  # warm-up: caches, first-call costs
    rate = best_rate(run, repeats)
    env.close()
    return rate


def vector_env_rate(env_id: str, num_envs: int, steps: int, repeats: int, hold: bool, **kwargs) -> tuple[float, str]:
    envs = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    envs.reset(seed=0)
    if hold is COMMIT:
        actions = np.ones((steps,) + envs.action_space.shape, dtype=envs.action_space.dtype)
    elif hold:
        actions = np.zeros((steps,) + envs.action_space.shape, dtype=envs.action_space.dtype)
    else:
        envs.action_space.seed(0)
        actions = np.stack([envs.action_space.sample() for _ in range(steps)])

    def run() -> int:
        for action in actions:
            envs.step(action)  # autoreset is the env's own, as in training
        return len(actions) * num_envs

    run()
    rate = best_rate(run, repeats)
    mode = str(envs.metadata.get("autoreset_mode", "?"))
    envs.close()
    return rate, mode


def build_time(repeats: int) -> float:
    """Seconds to construct a ShipLanding env for a new sea: vessel model, discretization, Riccati, forecasts."""
    best = np.inf
    for i in range(repeats):
        # A sea not seen before (the motion layer caches models by sea).
        hs = 2.0 + 0.137 * i
        start = time.perf_counter()
        env = gym.make("ShipLanding-v0", hs=hs, peak_period=9.0 + 0.01 * i)
        env.reset(seed=0)
        best = min(best, time.perf_counter() - start)
        env.close()
    return float(best)


def memory_per_env(small: int = 64, large: int = 1024) -> float:
    """Bytes per batched env: traced allocation difference between two batch sizes (the default env)."""
    return memory_per_env_of(small, large)


def budget_rate(num_envs: int, steps: int, budget_s: float, actions: str = COMMIT,
                env_id: str = "ShipLanding-v0", **kwargs) -> dict:
    """Env-steps/s of a batched env over at most ``steps`` steps or ``budget_s`` seconds,
    after a warm-up of 20 steps; for settings whose resets are too slow to repeat. Also the
    seconds of make + first reset and the episodes' mean length."""
    start = time.perf_counter()
    envs = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    envs.reset(seed=0)
    first = time.perf_counter() - start
    value = 1 if actions == COMMIT else 0
    action = np.full(envs.action_space.shape, value, dtype=envs.action_space.dtype)
    for _ in range(20):
        envs.step(action)
    ends = made = 0
    start = time.perf_counter()
    while made < steps and time.perf_counter() - start < budget_s:
        _, _, terminated, truncated, _ = envs.step(action)
        ends += int(np.count_nonzero(terminated | truncated))
        made += 1
    elapsed = time.perf_counter() - start
    envs.close()
    return {"num_envs": num_envs, "rate": made * num_envs / elapsed, "steps": made,
            "episode_steps": made * num_envs / max(ends, 1), "first_reset_s": first}


def make_reset_times(world: str, resets: int, **kwargs) -> dict:
    """Seconds of the first ``gym.make`` in this process (builds what the world needs, or
    reads it from the disk cache), of a second make (in-process cache), and of a reset
    (best of ``resets``, new seeds)."""
    out = {}
    for label in ("first_make_s", "make_s"):
        start = time.perf_counter()
        env = gym.make("ShipLanding-v0", world=world, **kwargs)
        out[label] = time.perf_counter() - start
        if label == "first_make_s":
            env.close()
    best = np.inf
    for seed in range(resets + 1):
        start = time.perf_counter()
        env.reset(seed=seed)
        if seed:  # the first reset may still build what the make left
            best = min(best, time.perf_counter() - start)
    out["reset_s"] = float(best)
    env.close()
    return out


def env_motion_config(world: str, **changes):
    """The MotionConfig a ShipLanding-v0 env of ``world`` runs, with ``changes`` (dataclasses.replace)."""
    import dataclasses

    vessel = changes.pop("vessel", None)
    env = gym.make("ShipLanding-v0", world=world, **({} if vessel is None else {"vessel": vessel}))
    config = env.unwrapped.task.motion.config
    env.close()
    return dataclasses.replace(config, **changes)


def motion_step_time(num_envs: int, steps: int, repeats: int, config, predictor_only: bool = False) -> float:
    """Seconds per step of a motion core alone (no task, no observation), or with ``predictor_only``
    of its predictor alone, best of ``repeats``."""
    from ship_env.motion import deck_motion

    motion = deck_motion(config, num_envs)
    motion.reset([np.random.default_rng(i) for i in range(num_envs)])
    motion.step()
    # The predictor alone (the wave field's filter and calibration) on the last measurements,
    # or the whole motion core's step (truth, sensors, predictor).
    predictor = getattr(motion, "_predictor", None) if predictor_only else None
    y = np.array(motion.measured_now)
    run = motion.step if predictor is None else (lambda: predictor.step(y))
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(steps):
            run()
        best = min(best, (time.perf_counter() - start) / steps)
    return float(best)


def design_cache_size() -> dict:
    """Entries and bytes (the arrays they hold, two attribute levels deep) of the per-process design cache."""
    from ship_env.motion.designs import _CACHE_SIZE, DesignCache

    def nbytes(value, depth: int = 0) -> int:
        if isinstance(value, np.ndarray):
            return value.nbytes
        if depth > 2:
            return 0
        items = value.__dict__.values() if hasattr(value, "__dict__") else (
            value if isinstance(value, (list, tuple)) else ())
        return sum(nbytes(v, depth + 1) for v in items)

    cache = DesignCache._cache
    return {"entries": len(cache), "limit": _CACHE_SIZE, "bytes": sum(nbytes(v) for v in cache.values())}


def memory_per_env_of(small: int, large: int, **kwargs) -> float:
    """Bytes per batched env configured with ``kwargs``: traced allocation difference between two
    batch sizes (designs built first, outside the trace)."""
    warm = gym.make_vec("ShipLanding-v0", num_envs=small, vectorization_mode="vector_entry_point", **kwargs)
    warm.reset(seed=0)
    warm.close()
    sizes = []
    for num_envs in (small, large):
        tracemalloc.start()
        envs = gym.make_vec("ShipLanding-v0", num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
        envs.reset(seed=0)
        envs.step(np.zeros(num_envs, dtype=np.int64))
        current, _ = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        sizes.append(current)
        envs.close()
    return (sizes[1] - sizes[0]) / (large - small)


def measure(quick: bool, repeats: int) -> dict:
    single_steps = 400 if quick else 5000
    batch_steps = 20 if quick else 200
    sizes = (1, 64) if quick else BATCH_SIZES
    hold = np.zeros(single_steps, dtype=np.int64)

    import scipy.linalg  # noqa: F401  load scipy's BLAS too, so that the thread report covers it

    result: dict = {
        "cpu": cpu_name(),
        "blas_threads": blas_threads(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "gymnasium": gym.__version__,
        "quick": quick,
        "single": {},
        "vector": [],
    }
    pendulum = single_env_rate("Pendulum-v1", single_steps, repeats)
    cartpole = single_env_rate("CartPole-v1", single_steps, repeats)
    result["single"]["Pendulum-v1"] = pendulum
    result["single"]["CartPole-v1"] = cartpole
    for predictor in PREDICTORS:
        rate = single_env_rate("ShipLanding-v0", single_steps, repeats, actions=hold, predictor=predictor)
        result["single"][f"ShipLanding-v0 ({predictor})"] = rate
    crane = single_env_rate("CraneTransfer-v0", single_steps, repeats, actions=hold)
    result["single"]["CraneTransfer-v0 (kalman)"] = crane

    for num_envs in sizes:
        ours, mode = vector_env_rate("ShipLanding-v0", num_envs, batch_steps, repeats, hold=True)
        reference, _ = vector_env_rate("CartPole-v1", num_envs, batch_steps, repeats, hold=False)
        result["vector"].append({"num_envs": num_envs, "ship_landing": ours, "cartpole_vector": reference,
                                 "autoreset_mode": mode})

    # Cost against the number of horizons at a fixed batch (linear growth expected).
    num_envs = 64 if quick else 1024
    horizon_sets = {5: (1.0, 2.0, 4.0, 6.0, 10.0),
                    10: (0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0),
                    20: tuple(np.round(np.arange(0.5, 10.01, 0.5), 10))}
    result["horizons"] = []
    for count, horizons in horizon_sets.items():
        rate, _ = vector_env_rate("ShipLanding-v0", num_envs, batch_steps, repeats, hold=True, horizons=horizons)
        result["horizons"].append({"num_envs": num_envs, "horizons": count, "ship_landing": rate})
    result["build_time_s"] = build_time(2 if quick else 5)
    result["memory_per_env_bytes"] = memory_per_env(8, 64) if quick else memory_per_env()
    result.update(measure_resets(quick, repeats, batch_steps))
    return result


def measure_resets(quick: bool, repeats: int, batch_steps: int) -> dict:
    """Issue 14's settings: episode ends, random seas, the realistic world, make and reset times."""
    budget = 4.0 if quick else 20.0
    out: dict = {}
    # Episodes that end (commit at once: ~50 steps) against holding (truncation after 600), fixed sea.
    n_ends = 64 if quick else 1024
    hold, _ = vector_env_rate("ShipLanding-v0", n_ends, batch_steps, repeats, hold=True)
    ends, _ = vector_env_rate("ShipLanding-v0", n_ends, batch_steps, repeats, hold=COMMIT)
    out["episode_ends"] = {"num_envs": n_ends, "hold": hold, "commit": ends}

    # Random seas with episode ends against the fixed sea with the same episodes.
    out["random_seas"] = []
    plans = [("dd963-papers", (1, 8))] if quick else [("dd963", (1, 64)), ("dd963-papers", RANDOM_SIZES)]
    for vessel, sizes in plans:
        for num_envs in sizes:
            fixed, _ = vector_env_rate("ShipLanding-v0", num_envs, batch_steps, repeats, hold=COMMIT, vessel=vessel)
            try:
                row = budget_rate(num_envs, batch_steps, budget, vessel=vessel, **RANDOM_SEAS)
            except ValueError as error:  # a sea with no steady-state filter (reported, not hidden)
                row = {"num_envs": num_envs, "rate": float("nan"), "error": str(error)[:120]}
            row.update(vessel=vessel, fixed=fixed)
            out["random_seas"].append(row)

    # The realistic world: make and reset, its step against the ideal world's, random seas.
    # (The default vessel: the realistic world's bank fails to build for dd963-papers.)
    vessel = "dd963"
    out["make_reset"] = {world: make_reset_times(world, 1 if quick else 3, vessel=vessel)
                         for world in ("ideal", "realistic")}
    out["worlds"] = []
    for num_envs in ((1, 8) if quick else (1, 64, 256)):
        row = {"num_envs": num_envs}
        for world, seas in (("ideal", {}), ("realistic", {}), ("realistic", REALISTIC_SEAS)):
            label = world + (" random" if seas else "")
            row[label] = budget_rate(num_envs, batch_steps, budget, world=world, vessel=vessel, **seas)["rate"]
        out["worlds"].append(row)
    # The estimated-sea predictor's step against the matched (one) filter's, the realistic truth.
    out["predictor_step"] = []
    estimated = env_motion_config("realistic", vessel=vessel)
    nominal = env_motion_config("realistic", vessel=vessel, filter_design="nominal", predictor="kalman")
    for num_envs in (1, 256) if not quick else (1, 8):
        steps = 200 if num_envs == 1 else 20
        out["predictor_step"].append({
            "num_envs": num_envs,
            "estimated_s": motion_step_time(num_envs, steps, repeats, estimated, predictor_only=True),
            "matched_s": motion_step_time(num_envs, steps, repeats, nominal, predictor_only=True),
            "motion_estimated_s": motion_step_time(num_envs, steps, repeats, estimated),
            "motion_matched_s": motion_step_time(num_envs, steps, repeats, nominal)})
    small, large = (4, 16) if quick else (16, 128)
    out["memory_per_env_bytes_by_setting"] = {
        "ideal, random seas (dd963-papers)": memory_per_env_of(small, large, vessel="dd963-papers", **RANDOM_SEAS),
        f"realistic ({vessel})": memory_per_env_of(small, large, world="realistic", vessel=vessel),
    }
    out["design_cache"] = design_cache_size()
    return out


def table(result: dict) -> str:
    single = result["single"]
    pendulum = single["Pendulum-v1"]
    lines = [
        f"CPU: {result['cpu']}; Python {result['python']}, numpy {result['numpy']}, "
        f"gymnasium {result['gymnasium']}{' (quick run)' if result['quick'] else ''}",
        f"BLAS threads: {result['blas_threads']}",
        "",
        "Single env (gymnasium.make, default wrappers), steps/s and ratio to Pendulum-v1:",
        "",
        "| env | steps/s | / Pendulum-v1 |",
        "|---|---:|---:|",
    ]
    for name, rate in single.items():
        lines.append(f"| {name} | {rate:,.0f} | {rate / pendulum:.2f} |")
    lines += [
        "",
        "Batched env (make_vec, vector_entry_point), env-steps/s and ratio to CartPoleVectorEnv:",
        "",
        "| N | ShipLanding-v0 | CartPoleVectorEnv | ratio | autoreset |",
        "|---:|---:|---:|---:|---|",
    ]
    for row in result["vector"]:
        lines.append(f"| {row['num_envs']} | {row['ship_landing']:,.0f} | {row['cartpole_vector']:,.0f} | "
                     f"{row['ship_landing'] / row['cartpole_vector']:.3f} | {row['autoreset_mode']} |")
    lines += ["", "Step cost against the number of forecast horizons:", "",
              "| N | horizons | env-steps/s | us per env-step |", "|---:|---:|---:|---:|"]
    for row in result["horizons"]:
        lines.append(f"| {row['num_envs']} | {row['horizons']} | {row['ship_landing']:,.0f} | "
                     f"{1e6 / row['ship_landing']:.3f} |")
    lines += ["", f"Building a model and its filter for a new sea (Riccati included): "
                  f"{result['build_time_s'] * 1e3:.0f} ms",
              f"Memory per batched env: {result['memory_per_env_bytes'] / 1024:.1f} KiB"]
    if "episode_ends" in result:
        lines += reset_table(result)
    return "\n".join(lines) + "\n"


def reset_table(result: dict) -> list[str]:
    e = result["episode_ends"]
    lines = ["", f"Episode ends (fixed sea, N = {e['num_envs']}): hold {e['hold']:,.0f}, commit at once "
                 f"(~50-step episodes) {e['commit']:,.0f} env-steps/s: **{e['commit'] / e['hold']:.2f}** of holding",
             "", "Random seas (hs 1-6 m, Tp 6-14 s, heading 90-180 deg, speed 0-8 m/s), commit at once, "
                 "against the fixed sea with the same episodes:", "",
             "| vessel | N | fixed sea | random seas | ratio | make + first reset s | episode steps |",
             "|---|---:|---:|---:|---:|---:|---:|"]
    for row in result["random_seas"]:
        if "error" in row:
            lines.append(f"| {row['vessel']} | {row['num_envs']} | {row['fixed']:,.0f} | failed: {row['error']} | | | |")
            continue
        lines.append(f"| {row['vessel']} | {row['num_envs']} | {row['fixed']:,.0f} | {row['rate']:,.0f} | "
                     f"**{row['rate'] / row['fixed']:.4f}** | {row['first_reset_s']:.1f} | {row['episode_steps']:.0f} |")
    lines += ["", "Make and reset (single env, seconds; first make = the first in this process):", "",
              "| world | first make | make | reset |", "|---|---:|---:|---:|"]
    for world, t in result["make_reset"].items():
        lines.append(f"| {world} | {t['first_make_s']:.3f} | {t['make_s']:.3f} | {t['reset_s']:.4f} |")
    lines += ["", "Worlds (commit at once, env-steps/s; realistic random: hs 1-6 m, Tp 6-14 s):", "",
              "| N | ideal | realistic | realistic random | realistic / ideal | realistic random / ideal |",
              "|---:|---:|---:|---:|---:|---:|"]
    for row in result["worlds"]:
        lines.append(f"| {row['num_envs']} | {row['ideal']:,.0f} | {row['realistic']:,.0f} | "
                     f"{row['realistic random']:,.0f} | {row['realistic'] / row['ideal']:.3f} | "
                     f"**{row['realistic random'] / row['ideal']:.3f}** |")
    lines += ["", "Estimated-sea predictor (the bank, filter_design 'estimated') against one filter ('nominal'), "
                  "realistic world, ms a step (predictor: filter + calibration; motion: truth, sensors, predictor):",
              "", "| N | estimated | one filter | ratio | motion, estimated | motion, one filter | ratio |",
              "|---:|---:|---:|---:|---:|---:|---:|"]
    for row in result["predictor_step"]:
        lines.append(f"| {row['num_envs']} | {row['estimated_s'] * 1e3:.3f} | {row['matched_s'] * 1e3:.3f} | "
                     f"**{row['estimated_s'] / row['matched_s']:.1f}** | {row['motion_estimated_s'] * 1e3:.3f} | "
                     f"{row['motion_matched_s'] * 1e3:.3f} | {row['motion_estimated_s'] / row['motion_matched_s']:.1f} |")
    lines += [""] + [f"Memory per batched env, {name}: {value / 1024:.1f} KiB"
                     for name, value in result["memory_per_env_bytes_by_setting"].items()]
    c = result["design_cache"]
    lines.append(f"Design cache at the end of the run: {c['entries']} entries (limit {c['limit']}), "
                 f"{c['bytes'] / 2**20:.1f} MiB of arrays")
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a few seconds, to prove the script works")
    parser.add_argument("--repeats", type=int, default=None, help="timing repeats (best is kept; default 3, quick 1)")
    parser.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    parser.add_argument("--blas-threads", type=int, default=1,
                        help="BLAS threads during the measurement (default 1: the targets are per core)")
    args = parser.parse_args(argv)
    if args.blas_threads < 1:
        print("throughput.py: --blas-threads must be >= 1", file=sys.stderr)
        return 2
    wanted = str(args.blas_threads)
    if argv is None and any(os.environ.get(v) != wanted for v in _THREAD_VARS):
        # numpy was loaded before the thread variables could be set: start again with them.
        os.environ.update({v: wanted for v in _THREAD_VARS})
        sys.stdout.flush()
        os.execv(sys.executable, [sys.executable, os.path.abspath(__file__), *sys.argv[1:]])
    limit = _limit_blas(args.blas_threads)
    repeats = args.repeats if args.repeats is not None else (1 if args.quick else 3)
    if repeats < 1:
        print("throughput.py: --repeats must be >= 1", file=sys.stderr)
        return 2
    try:
        result = measure(args.quick, repeats)
    finally:
        if limit is not None:
            limit.restore_original_limits()
    if args.json:
        sys.stdout.write(json.dumps(result) + "\n")
    else:
        sys.stdout.write(table(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
