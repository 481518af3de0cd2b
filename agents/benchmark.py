"""The scripted benchmark: every agent over a grid of seas, on common random numbers.

Seeds and episodes. Episode ``e`` (0-based) of every cell is reset with seed
``seed + e``, for every agent: each agent meets the same sea records, so differences
between agents are the agents', not the seas'. (Cells share the seeds too: the same
normal draws drive different seas, which makes cells correlated but comparable.)

One env per cell. All agents of a cell run in one batched vector env
(``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")``, predictor
"kalman"); each agent owns a block of its slots, and a slot whose episode ends is reset
(``reset_mask``) with the seed of the agent's next episode. The vector env gives every
env its own generator, and a masked reset with seed s starts exactly the episode that
``gymnasium.make(...).reset(seed=s)`` starts (tests/test_benchmark.py checks it).

Views. Every agent gets a *view* of the one env of the cell (predictor "kalman", or
"adaptive" for realistic, imperfect knowledge of the sea): "kalman" (the observation as
is: the env's own forecasts), "none" (the forecast blocks dropped: what an env with
predictor="none" observes) and "oracle" (the forecast blocks replaced by the true future
at the horizons, std 0: what predictor="oracle" observes). The views were needed while
the Kalman estimate was drawn jointly with the truth (another predictor, other seas for
the same seed); since DeckMotion draws the truth first, every predictor gives the same
seas, so separate envs would do too -- one env with views is kept: it is correct, and
one batch for all agents is faster.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections import Counter
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from agents.files import save_figure_atomic, write_atomic
from agents.rules import RULE_AGENTS, RuleAgent, TaskSpec, make_rule_agent, parse_agent_spec
from agents.training import load_model
from ship_env.envs.config import DEFAULT_SEA_STATE
from ship_env.motion import DEFAULT_HEADING, DEFAULT_SPEED, PREDICTORS as ENV_PREDICTORS

DEFAULT_AGENTS = ("immediate", "non-predictive", "predictive", "oracle")
#: The views, each named after the env predictor whose observation it reproduces: forecasts
#: as the env gives them ("kalman": any forecasting predictor, "wiener" and "adaptive" have
#: its layout), none, or the truth; what a policy trained on agents.training.PREDICTORS and
#: the rule agents observe.
VIEWS = ("kalman", "none", "oracle")
#: Env predictors whose observation the views are cut from: those whose forecasts are
#: estimates (same layout, own forecasts); "none" has no forecast blocks to fill, and
#: "oracle" is what the views make of the truth.
VIEW_PREDICTORS = tuple(p for p in ENV_PREDICTORS if p not in ("none", "oracle"))
#: The observation exactly as the env gives it (``ship-env evaluate`` on the model's own env).
NATIVE = "native"


# --------------------------------------------------------------------------- statistics

def wilson_interval(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """95 % Wilson score interval of a binomial proportion (z for 95 % by default)."""
    if n <= 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    # At 0 or n successes the bound is exactly 0 or 1 (rounding would leave 1 - 1e-16).
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return (lo, hi)


# --------------------------------------------------------------------------- the grid

@dataclass(frozen=True)
class Sea:
    """One cell of the grid: hs m, peak_period s, heading deg, speed m/s (and its code)."""

    hs: float
    peak_period: float
    heading: float
    speed: float
    code: int | None = None

    @property
    def label(self) -> str:
        code = f"SS{self.code} " if self.code is not None else ""
        return f"{code}Hs {self.hs:g} m, Tp {self.peak_period:.1f} s, {self.heading:g} deg, {self.speed:.2f} m/s"

    def as_dict(self) -> dict[str, float]:
        return {"hs": self.hs, "peak_period": self.peak_period, "heading": self.heading, "speed": self.speed}

    def env_kwargs(self) -> dict[str, float]:
        return self.as_dict()


def sea_grid(sea_states: Sequence[int] = (DEFAULT_SEA_STATE,), headings: Sequence[float] = (DEFAULT_HEADING,),
             speeds: Sequence[float] = (DEFAULT_SPEED,), hs: float | None = None, peak_period: float | None = None,
             ) -> list[Sea]:
    """The product sea states x headings x speeds; ``hs``/``peak_period`` override the
    sea states with one sea (either alone replaces that value of every sea state)."""
    from ship_env.sea import SeaState

    seas = []
    if hs is not None and peak_period is not None:
        bases = [(None, hs, peak_period)]
    else:
        bases = []
        for code in sea_states:
            s = SeaState.from_code(int(code))
            bases.append((None if hs is not None or peak_period is not None else int(code),
                          s.hs if hs is None else hs, s.peak_period if peak_period is None else peak_period))
    for code, h, tp in bases:
        for heading in headings:
            for speed in speeds:
                seas.append(Sea(float(h), float(tp), float(heading), float(speed), code))
    if len(set(seas)) != len(seas):
        raise ValueError("the sea grid lists the same sea twice")
    return seas


# --------------------------------------------------------------------------- agents

@dataclass
class Contestant:
    """An agent in the benchmark: a name, an SB3-style policy and the observation view it needs."""

    name: str
    policy: Any                       # has predict(obs, state, episode_start, deterministic)
    view: str                         # "kalman", "none" or "oracle"
    params: dict[str, float] = field(default_factory=dict)


def rule_contestant(text: str, spec: TaskSpec) -> Contestant:
    """'predictive' or 'predictive:k=2' -> a Contestant (its name is the text given)."""
    name, params = parse_agent_spec(text)
    agent: RuleAgent = make_rule_agent(name, spec, **params)
    return Contestant(text.strip(), agent, agent.view, params)


def model_contestant(name: str, path: Path, spec: TaskSpec, native: bool = False) -> Contestant:
    """A trained SB3 model; its view from config.json beside it, else from its observation
    size. ``native``: it observes the env as built (``ship-env evaluate``)."""
    model, config = load_model(path)
    predictor = (config or {}).get("predictor")
    size = int(np.prod(model.observation_space.shape))
    if native:
        view, want = NATIVE, spec.obs_dim
    else:
        if predictor is None:
            predictor = "kalman" if size == spec.obs_dim else "none"
        view = predictor if predictor in VIEWS else "kalman"
        want = spec.obs_dim if view != "none" else spec.without_forecasts().obs_dim
        if hasattr(model.action_space, "n") == spec.continuous:
            raise ValueError(f"model {name!r} has {'discrete' if hasattr(model.action_space, 'n') else 'continuous'}"
                             f" actions, the benchmark's {spec.env_id} the other kind (evaluate it with "
                             "`ship-env evaluate`, which builds the model's own env)")
    if size != want:
        raise ValueError(f"model {name!r} ({path}) observes {size} numbers; {spec.env_id} with view "
                         f"{view!r} gives {want} (was it trained on another env or horizons?)")
    return Contestant(name, model, view)


# --------------------------------------------------------------------------- running

@dataclass
class Episode:
    """One finished episode (a row of results.csv). Times s, velocities m/s, angles deg."""

    agent: str
    cell: int
    hs: float
    peak_period: float
    heading: float
    speed: float
    episode: int
    seed: int
    success: bool
    reason: str                      # '' if safe, env's failure reason, or 'timeout'
    wait_s: float
    steps: int
    contact: bool
    relative_velocity: float         # closing speed at the judged instant (NaN if none)
    deck_velocity: float
    deck_roll_deg: float
    deck_pitch_deg: float
    excess: float
    sea_signature: str               # digest of the true deck motion over the first max-horizon s


class ObservationViews:
    """The observation each view gets from the one env of a cell (see the module docstring).

    ``views(view, obs, rows)`` takes the env's observations ``obs`` (N, D) and returns
    those of its rows ``rows`` as view ``view`` sees them: "kalman" and "native" as they
    are; "none" without the forecast blocks (what predictor="none" observes); "oracle"
    with the forecast means replaced by the true future of those rows, std 0 (what
    predictor="oracle" observes, clipped to the observation space like it).
    """

    def __init__(self, venv: Any, spec: TaskSpec) -> None:
        self.venv = venv
        self.spec = spec
        self.none_dim = spec.without_forecasts().obs_dim
        space = venv.single_observation_space
        self.low, self.high = space.low, space.high
        self.fm, self.fs = spec.slices.get("forecast_mean"), spec.slices.get("forecast_std")

    def __call__(self, view: str, obs: np.ndarray, rows: np.ndarray) -> np.ndarray:
        if view in ("kalman", NATIVE):
            return obs[rows]
        if view == "none":
            return obs[rows, :self.none_dim]
        out = obs[rows].copy()
        truth = self.venv.unwrapped.task.motion.true_future[rows]          # (n, H, 4) SI
        fm = self.fm
        values = truth.reshape(truth.shape[0], -1) / self.spec.scale[fm]
        out[:, fm] = np.clip(values, self.low[fm], self.high[fm])
        out[:, self.fs] = 0.0
        return out


def sea_signature(motion: Any, i: int) -> str:
    """An episode's ``sea_signature`` (results.csv): a digest of env ``i``'s true deck motion
    now and at the horizons (m, m/s, rad) in ``motion`` (an env's ``task.motion``, just
    after reset). Rounded to 1e-8 first: batches of different sizes sum in different
    orders (differences ~1e-15), and the same seed must give the same signature."""
    truth = np.concatenate([motion.true_now[i][None], motion.true_future[i]])
    rounded = np.round(np.asarray(truth, dtype=np.float64), 8) + 0.0  # + 0.0: no -0.0
    return hashlib.sha1(np.ascontiguousarray(rounded).tobytes()).hexdigest()[:12]


def make_vector_env(env_id: str, num_envs: int, env_kwargs: dict[str, Any], predictor: str | None = None) -> Any:
    """The batched env of one cell (no autoreset: the harness resets each slot itself)."""
    import gymnasium as gym
    from gymnasium.vector import AutoresetMode

    import ship_env  # noqa: F401  registers the ids

    kwargs = dict(env_kwargs) if predictor is None else {**env_kwargs, "predictor": predictor}
    return gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                        autoreset_mode=AutoresetMode.DISABLED, **kwargs)


def run_cell(env_id: str, sea: Sea, cell: int, contestants_for: Callable[[TaskSpec], list[Contestant]],
             episodes: int, seed: int = 0, slots: int = 64, env_kwargs: dict[str, Any] | None = None,
             progress: Callable[[int], Any] | None = None, predictor: str | None = None) -> list[Episode]:
    """Run ``episodes`` episodes per contestant in one sea; returns one Episode per run.

    ``contestants_for(spec)`` builds the agents for this cell's env. ``slots``: envs per
    agent (the batch width). ``progress(n)`` is called with finished episodes.
    ``predictor``: the env's (None: its world's forecasts; views need an env with forecasts)."""
    width = max(1, min(slots, episodes))
    kwargs = {**(env_kwargs or {}), **sea.env_kwargs()}
    probe = make_vector_env(env_id, 1, kwargs, predictor)
    spec = TaskSpec.from_env(probe)
    probe.close()
    contestants = contestants_for(spec)
    if predictor is not None and predictor not in VIEW_PREDICTORS and any(c.view != NATIVE for c in contestants):
        raise ValueError(f"views need an env with forecasts: predictor in {VIEW_PREDICTORS}, got {predictor!r}")
    n_agents = len(contestants)
    venv = make_vector_env(env_id, n_agents * width, kwargs, predictor)
    views = ObservationViews(venv, spec)
    motion = venv.unwrapped.task.motion
    n = venv.num_envs
    owner = np.repeat(np.arange(n_agents), width)                 # slot -> agent index
    rows_of = [np.flatnonzero(owner == a) for a in range(n_agents)]
    episode_of = np.full(n, -1)                                   # slot -> episode index (-1 idle)
    steps_of = np.zeros(n, dtype=int)                             # slot -> steps in its episode
    next_episode = np.zeros(n_agents, dtype=int)
    idle_seed = seed + episodes + 1_000_003                      # dummy episodes, never recorded

    def assign(slots_: np.ndarray) -> list[int | None]:
        seeds: list[int | None] = [None] * n
        for i in slots_:
            a = owner[i]
            steps_of[i] = 0
            if next_episode[a] < episodes:
                episode_of[i] = next_episode[a]
                next_episode[a] += 1
                seeds[i] = seed + int(episode_of[i])
            else:
                episode_of[i] = -1
                seeds[i] = idle_seed + int(i)
        return seeds

    obs, _ = venv.reset(seed=assign(np.arange(n)))
    signature = {i: sea_signature(motion, i) for i in range(n)}
    states: list[Any] = [None] * n_agents
    starts = [np.ones(width, bool) for _ in range(n_agents)]
    results: list[Episode] = []
    actions = np.zeros(n, dtype=np.int64)
    while (episode_of >= 0).any():
        for a, c in enumerate(contestants):
            rows = rows_of[a]
            act, states[a] = c.policy.predict(views(c.view, obs, rows), state=states[a],
                                              episode_start=starts[a], deterministic=True)
            actions[rows] = np.asarray(act).reshape(rows.size)
            starts[a] = np.zeros(width, bool)
        obs, _, terminated, truncated, info = venv.step(actions)
        steps_of += 1
        ended = terminated | truncated
        if not ended.any():
            continue
        done = np.flatnonzero(ended)
        for i in done:
            if episode_of[i] >= 0:
                results.append(_episode(contestants[owner[i]].name, cell, sea, int(episode_of[i]), seed,
                                        info, int(i), bool(terminated[i]), signature[i], int(steps_of[i])))
                if progress is not None:
                    progress(1)
        seeds = assign(done)
        obs, _ = venv.reset(seed=seeds, options={"reset_mask": ended})
        for i in done:
            signature[i] = sea_signature(motion, i)
            a = owner[i]
            starts[a][i - rows_of[a][0]] = True
    venv.close()
    return results


def _info_value(info: dict[str, Any], key: str, i: int, default: Any) -> Any:
    if key in info and info.get(f"_{key}", np.ones(1, bool))[i]:
        value = info[key][i]
        return value.item() if isinstance(value, np.generic) else value
    return default


def _episode(agent: str, cell: int, sea: Sea, episode: int, seed: int, info: dict[str, Any], i: int,
             terminated: bool, signature: str, steps: int) -> Episode:
    nan = float("nan")
    success = bool(_info_value(info, "success", i, False)) if terminated else False
    reason = str(_info_value(info, "failure_reason", i, "")) if terminated else "timeout"
    wait = float(_info_value(info, "time_waited", i, nan))
    return Episode(
        agent=agent, cell=cell, **sea.as_dict(), episode=episode, seed=seed + episode, success=success,
        reason=reason, wait_s=wait, steps=steps, contact=bool(_info_value(info, "contact", i, False)),
        relative_velocity=float(_info_value(info, "relative_velocity", i, nan)),
        deck_velocity=float(_info_value(info, "deck_velocity", i, nan)),
        deck_roll_deg=float(_info_value(info, "deck_roll_deg", i, nan)),
        deck_pitch_deg=float(_info_value(info, "deck_pitch_deg", i, nan)),
        excess=float(_info_value(info, "excess", i, nan)), sea_signature=signature,
    )


# --------------------------------------------------------------------------- summaries

@dataclass
class CellSummary:
    """Per agent and sea: success rate with its 95 % Wilson interval, waits (s), closing
    speeds (m/s) at the judged instant, and failure reasons with counts."""

    agent: str
    cell: int
    sea: dict[str, float]
    episodes: int
    successes: int
    success_rate: float
    success_ci95: tuple[float, float]
    mean_wait_s: float
    p90_wait_s: float
    timeout_rate: float
    relative_velocity_mean: float | None
    relative_velocity_p50: float | None
    relative_velocity_p90: float | None
    relative_velocity_max: float | None
    failure_reasons: dict[str, int]

    def as_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["success_ci95"] = list(self.success_ci95)
        return d


def _finite_or_none(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def summarize(episodes: Sequence[Episode], agent_order: Sequence[str] | None = None) -> list[CellSummary]:
    """One CellSummary per (agent, cell): cells in order, agents in ``agent_order`` (else as
    they first appear)."""
    groups: dict[tuple[str, int], list[Episode]] = {}
    for e in episodes:
        groups.setdefault((e.agent, e.cell), []).append(e)
    order_cells = sorted({e.cell for e in episodes})
    order_agents = list(agent_order) if agent_order is not None else list(dict.fromkeys(e.agent for e in episodes))
    out = []
    for cell in order_cells:
        for agent in order_agents:
            rows = groups.get((agent, cell))
            if not rows:
                continue
            n = len(rows)
            k = sum(r.success for r in rows)
            waits = np.array([r.wait_s for r in rows])
            rv = np.array([r.relative_velocity for r in rows if r.contact and np.isfinite(r.relative_velocity)])
            stat = (lambda f: _finite_or_none(f(rv)) if rv.size else None)  # noqa: E731
            reasons = Counter(r.reason for r in rows if not r.success)
            first = rows[0]
            out.append(CellSummary(
                agent=agent, cell=cell,
                sea={"hs": first.hs, "peak_period": first.peak_period, "heading": first.heading, "speed": first.speed},
                episodes=n, successes=int(k), success_rate=k / n, success_ci95=wilson_interval(int(k), n),
                mean_wait_s=float(np.mean(waits)), p90_wait_s=float(np.percentile(waits, 90)),
                timeout_rate=sum(r.reason == "timeout" for r in rows) / n,
                relative_velocity_mean=stat(np.mean), relative_velocity_p50=stat(np.median),
                relative_velocity_p90=stat(lambda a: np.percentile(a, 90)), relative_velocity_max=stat(np.max),
                failure_reasons=dict(sorted(reasons.items(), key=lambda kv: (-kv[1], kv[0]))),
            ))
    return out


def json_rows(summaries: Sequence[CellSummary]) -> list[dict[str, Any]]:
    """The --json ``results`` rows (documented keys first, then the extra statistics)."""
    rows = []
    for s in summaries:
        row = {"agent": s.agent, "sea": s.sea, "episodes": s.episodes, "success_rate": s.success_rate,
               "success_ci95": list(s.success_ci95), "mean_wait_s": s.mean_wait_s}
        row.update({k: v for k, v in s.as_json().items() if k not in row})
        rows.append(row)
    return rows


def markdown_summary(summaries: Sequence[CellSummary], seas: Sequence[Sea], header: str = "") -> str:
    """summary.md: one table per sea, agents as rows."""
    lines = [header] if header else []
    for cell, sea in enumerate(seas):
        rows = [s for s in summaries if s.cell == cell]
        if not rows:
            continue
        lines += ["", f"### {sea.label}", "",
                  "| agent | episodes | success | 95 % CI | mean wait s | p90 wait s | closing speed p50 / p90 m/s | failures |",
                  "|---|---:|---:|---|---:|---:|---|---|"]
        for s in rows:
            lo, hi = s.success_ci95
            rv = ("-" if s.relative_velocity_p50 is None
                  else f"{s.relative_velocity_p50:.2f} / {s.relative_velocity_p90:.2f}")
            fails = ", ".join(f"{k} {v}" for k, v in s.failure_reasons.items()) or "-"
            lines.append(f"| {s.agent} | {s.episodes} | {s.success_rate:.1%} | {lo:.1%}-{hi:.1%} | "
                         f"{s.mean_wait_s:.1f} | {s.p90_wait_s:.1f} | {rv} | {fails} |")
    return "\n".join(lines) + "\n"


CSV_FIELDS = tuple(Episode.__dataclass_fields__)


def csv_text(episodes: Sequence[Episode]) -> str:
    import csv
    import io

    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_FIELDS)
    for e in episodes:
        d = asdict(e)
        writer.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in (d[k] for k in CSV_FIELDS)])
    return buf.getvalue()


# --------------------------------------------------------------------------- plots

def _sea_axis(seas: Sequence[Sea]) -> tuple[np.ndarray, list[str], str]:
    """x positions and labels: Hs when only the sea state varies, else the cell index."""
    varying = {k for k in ("heading", "speed") if len({getattr(s, k) for s in seas}) > 1}
    if not varying and len({s.hs for s in seas}) == len(seas):
        return np.array([s.hs for s in seas]), [f"{s.hs:g}" for s in seas], "significant wave height Hs, m"
    return np.arange(len(seas)), [f"{s.hs:g} m\n{s.heading:g} deg\n{s.speed:.1f} m/s" for s in seas], "sea"


def plot_success(summaries: Sequence[CellSummary], seas: Sequence[Sea], title: str) -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    x, labels, xlabel = _sea_axis(seas)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    agents = list(dict.fromkeys(s.agent for s in summaries))
    for j, agent in enumerate(agents):
        rows = {s.cell: s for s in summaries if s.agent == agent}
        cells = sorted(rows)
        xs = x[cells] + (j - (len(agents) - 1) / 2) * 0.02 * (np.ptp(x) or 1)
        p = np.array([rows[c].success_rate for c in cells])
        lo = np.array([rows[c].success_ci95[0] for c in cells])
        hi = np.array([rows[c].success_ci95[1] for c in cells])
        ax.errorbar(xs, 100 * p, yerr=100 * np.vstack([p - lo, hi - p]), marker="o", capsize=3, label=agent)
    ax.set_xticks(x, labels)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("success rate, % (95 % Wilson CI)")
    ax.set_ylim(-3, 103)
    ax.grid(alpha=0.3)
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_wait(episodes: Sequence[Episode], seas: Sequence[Sea], title: str) -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    agents = list(dict.fromkeys(e.agent for e in episodes))
    fig, ax = plt.subplots(figsize=(7, 4.2))
    width = 0.8 / max(1, len(agents))
    for j, agent in enumerate(agents):
        data = [[e.wait_s for e in episodes if e.agent == agent and e.cell == c] for c in range(len(seas))]
        pos = np.arange(len(seas)) + (j - (len(agents) - 1) / 2) * width
        keep = [k for k, d in enumerate(data) if d]
        bp = ax.boxplot([data[k] for k in keep], positions=pos[keep], widths=width * 0.9, whis=(10, 90),
                        showfliers=False, patch_artist=True)
        color = f"C{j}"
        for box in bp["boxes"]:
            box.set_facecolor(color)
            box.set_alpha(0.6)
        ax.plot([], [], color=color, lw=6, alpha=0.6, label=agent)
    ax.set_xticks(np.arange(len(seas)), [f"Hs {s.hs:g} m" if s.code is not None else s.label for s in seas],
                  fontsize=8)
    ax.set_ylabel("waiting time, s (box: quartiles, whiskers: 10-90 %)")
    ax.set_title(title)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def example_timeline(env_id: str, sea: Sea, agent_text: str, seed: int, env_kwargs: dict[str, Any] | None = None,
                     tail_s: float = 4.0, predictor: str | None = None) -> dict[str, Any]:
    """One episode of a rule agent on a single env, recorded for the timeline plot.

    Returns arrays over time (s): true deck z and vz at the task point, measured z, body
    height; the decision time; the forecast mean/std (z, vz) at the decision over the horizons."""
    import gymnasium as gym

    import ship_env  # noqa: F401

    kwargs = {**(env_kwargs or {}), **sea.env_kwargs()}
    env = gym.make(env_id, **(kwargs if predictor is None else {**kwargs, "predictor": predictor}))
    spec = TaskSpec.from_env(env)
    contestant = rule_contestant(agent_text, spec)
    task = env.unwrapped.task
    obs, _ = env.reset(seed=seed)
    rec: dict[str, list] = {"t": [], "deck_z": [], "deck_vz": [], "height": [], "roll_deg": [], "pitch_deg": []}
    decision: dict[str, Any] = {}
    state, start, info = None, True, {}
    t = 0.0

    def push() -> None:
        rec["t"].append(t)
        now = task.motion.true_now[0]
        rec["deck_z"].append(float(now[0]))
        rec["deck_vz"].append(float(now[1]))
        rec["roll_deg"].append(math.degrees(now[2]))
        rec["pitch_deg"].append(math.degrees(now[3]))
        rec["height"].append(float(task.height[0]))

    push()
    for _ in range(100000):
        view = obs if contestant.view == "kalman" else (
            obs[:spec.without_forecasts().obs_dim] if contestant.view == "none" else None)
        if view is None:
            raise ValueError("the timeline example runs kalman- or none-view agents")
        action, state = contestant.policy.predict(view, state, np.array([start]), True)
        start = False
        if int(action) == 1 and not decision:
            mean, std = spec.forecasts(obs[None].astype(np.float64))
            decision = {"t": t, "horizons": list(spec.horizons), "mean": mean[0].tolist(), "std": std[0].tolist()}
        obs, _, term, trunc, info = env.step(int(action))
        t = round(t + spec.dt, 9)
        push()
        if term or trunc:
            break
    env.close()
    return {"agent": agent_text, "sea": sea.as_dict(), "seed": seed, "series": rec, "decision": decision,
            "success": bool(info.get("success", False)), "reason": info.get("failure_reason", "timeout"),
            "relative_velocity": info.get("relative_velocity"),
            "limits": {"max_relative_velocity": spec.max_relative_velocity,
                       "body_speed": float(spec.body_speed(obs[None].astype(np.float64))[0]),
                       "kind": spec.kind},
            "k": contestant.params.get("k", 1.0)}


def plot_timeline(example: dict[str, Any]) -> Any:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    s = {k: np.asarray(v) for k, v in example["series"].items()}
    d = example["decision"]
    lim = example["limits"]
    k = example["k"]
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 5.6), sharex=True)
    ax1.plot(s["t"], s["deck_z"], color="C0", label="deck z at the task point (truth)")
    ax1.plot(s["t"], s["height"], color="k", lw=1.2, label="body height")
    ax2.plot(s["t"], s["deck_vz"], color="C0", label="deck vz (truth)")
    if lim["kind"] == "descent":
        ax2.axhline(lim["max_relative_velocity"] - lim["body_speed"], color="C3", ls="--",
                    label="vz limit (closing-speed limit - descent rate)")
    if d:
        h = np.asarray(d["horizons"])
        mean, std = np.asarray(d["mean"]), np.asarray(d["std"])
        tt = d["t"] + h
        for ax, q in ((ax1, 0), (ax2, 1)):
            ax.fill_between(tt, mean[:, q] - k * std[:, q], mean[:, q] + k * std[:, q], color="C1", alpha=0.3,
                            label=f"forecast at decision +- {k:g} std")
            ax.plot(tt, mean[:, q], color="C1", marker=".", lw=1)
            ax.axvline(d["t"], color="C2", lw=1.5, label="decision")
    outcome = "success" if example["success"] else f"failure ({example['reason']})"
    rv = example.get("relative_velocity")
    rv_text = f", closing speed {rv:.2f} m/s" if isinstance(rv, float) and np.isfinite(rv) else ""
    sea = example["sea"]
    ax1.set_title(f"{example['agent']}: Hs {sea['hs']:g} m, {sea['heading']:g} deg, seed {example['seed']}: "
                  f"{outcome}{rv_text}", fontsize=9)
    ax1.set_ylabel("m")
    ax2.set_ylabel("m/s")
    ax2.set_xlabel("time, s")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------- the whole run

@dataclass
class BenchmarkResult:
    env_id: str
    seas: list[Sea]
    episodes: list[Episode]
    summaries: list[CellSummary]
    config: dict[str, Any]

    def to_json(self) -> dict[str, Any]:
        return {"env": self.env_id, "config": self.config, "results": json_rows(self.summaries)}


def run_benchmark(env_id: str, seas: Sequence[Sea], agents: Sequence[str] = DEFAULT_AGENTS,
                  models: dict[str, Path] | None = None, episodes: int = 100, seed: int = 0, slots: int = 64,
                  env_kwargs: dict[str, Any] | None = None, progress: Callable[[int], Any] | None = None,
                  predictor: str | None = None) -> BenchmarkResult:
    """Run every agent (rule names, optionally 'name:key=value,...') and model over the seas.

    ``predictor`` None (the world's forecasts: "kalman" ideal, "wiener" realistic), or one
    with forecasts ("kalman", "adaptive", "wiener"): every agent observes a view of that env
    (models trained on one observe another's forecasts unchanged: same layout). Another
    predictor: the env is built with it and models observe it natively (``ship-env
    evaluate``); rule agents then need their own views and are refused."""
    models = dict(models or {})
    names = list(agents) + list(models)
    if len(set(names)) != len(names):
        raise ValueError(f"agent names must be unique, got {names}")
    for text in agents:
        name, _ = parse_agent_spec(text)
        if name not in RULE_AGENTS:
            raise ValueError(f"unknown agent {name!r}; rule agents: {sorted(RULE_AGENTS)} (models: --model NAME=FILE)")

    def contestants_for(spec: TaskSpec) -> list[Contestant]:
        native = predictor is not None and predictor not in VIEW_PREDICTORS
        return ([rule_contestant(a, spec) for a in agents]
                + [model_contestant(n, Path(p), spec, native=native) for n, p in models.items()])

    out: list[Episode] = []
    for cell, sea in enumerate(seas):
        out += run_cell(env_id, sea, cell, contestants_for, episodes, seed=seed, slots=slots,
                        env_kwargs=env_kwargs, progress=progress, predictor=predictor)
    config = {"env": env_id, "agents": names, "models": {k: str(v) for k, v in models.items()},
              "episodes": episodes, "seed": seed, "seeds": f"episode e of every cell and agent: seed {seed} + e",
              "seas": [s.as_dict() for s in seas], "env_kwargs": dict(env_kwargs or {}), "predictor": predictor}
    out.sort(key=lambda e: (e.cell, names.index(e.agent), e.episode))  # deterministic row order
    return BenchmarkResult(env_id, list(seas), out, summarize(out, names), config)


def write_outputs(result: BenchmarkResult, out: Path, example: dict[str, Any] | None = None,
                  header: str = "", plots: bool = True) -> list[Path]:
    """results.csv, summary.md, summary.json and (``plots``) the PNGs, each written atomically."""
    import matplotlib.pyplot as plt

    out = Path(out)
    written = []
    write_atomic(out / "results.csv", csv_text(result.episodes))
    write_atomic(out / "summary.md", markdown_summary(result.summaries, result.seas, header))
    write_atomic(out / "summary.json", json.dumps(result.to_json(), indent=2, allow_nan=False) + "\n")
    written += [out / "results.csv", out / "summary.md", out / "summary.json"]
    if not plots:
        return written
    figures = {"success_rate.png": plot_success(result.summaries, result.seas, f"{result.env_id}: success rate"),
               "waiting_time.png": plot_wait(result.episodes, result.seas, f"{result.env_id}: waiting time")}
    if example is not None:
        figures["example_timeline.png"] = plot_timeline(example)
    for name, fig in figures.items():
        save_figure_atomic(fig, out / name, dpi=110)
        plt.close(fig)
        written.append(out / name)
    return written
