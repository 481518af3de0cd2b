"""A learned record predictor: a GRU (or LSTM) with a Gaussian output per horizon and quantity.

Network. Each sample of the m measured channels is normalised by the stored scales,
``(y - input_mean) / input_scale``, and fed with a gap flag per channel (2 m inputs) to a
recurrent cell (``cell`` "gru" or "lstm", ``hidden`` units, ``layers`` layers); a linear
head maps its state after sample t to a mean and a log-std for every horizon and output
quantity (H x k x 2 numbers), in units of the stored output scales. Training minimises
the Gaussian negative log-likelihood ``log s + (x - mu)^2 / (2 s^2) + log(2 pi) / 2`` of
the true future ``x`` (:func:`train_network`), so the std is learned with the mean.

Gaps (NaN in a sample): the channel's last measured value is held (0, the training mean,
before its first one) and its gap flag is 1; the network was trained with gaps of that
kind injected (``gap_rate``), so it knows a held value is stale. Forecasts are NaN until
``warmup_steps`` samples (gaps included) have been fed: the training windows scored their
forecasts only after that much past, and the hidden state needs it to tell the sea.

Files: a directory with ``weights.pt`` (the state dict, loaded with ``weights_only``) and
``config.json`` (architecture, scales, channels, outputs, horizons, dt, warm-up, the
training data and settings, seed, torch version, validation numbers):
:meth:`LearnedModel.save`, :meth:`LearnedModel.load` and
:meth:`LearnedPredictor.load`, which checks the requested dt, channels, horizons and
outputs against the trained ones.

torch is optional for :mod:`predictors` (the ``rl`` extra installs it): it is imported
when a network is built or loaded, with an ImportError naming the extra if it is missing.
Nothing here imports ``ship_env``.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import _arguments as args
from .interface import Forecast, Predictor

__all__ = ["CELLS", "CONFIG_FILE", "WEIGHTS_FILE", "LearnedModel", "LearnedPredictor", "LearnedSpec", "Scores",
           "gap_inputs", "score", "train_network"]

CELLS = ("gru", "lstm")
CONFIG_FILE = "config.json"
WEIGHTS_FILE = "weights.pt"
FORMAT = "ship-env learned predictor"
FORMAT_VERSION = 1
#: Bounds of the log-std the head may output (normalised units): keeps the likelihood finite.
LOG_STD_RANGE = (-9.0, 4.0)


def _write_file(path: Path, write: Callable[[str], None]) -> None:
    """Write ``path`` atomically: ``write(temporary path)``, mode 0o666 & ~umask, rename."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        mask = os.umask(0o077)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _torch() -> Any:
    """The torch module, or an ImportError saying how to install it."""
    try:
        import torch
    except ImportError as error:  # pragma: no cover - torch is installed in the test env
        raise ImportError('predictors.learned needs the rl extra (torch): pip install "ship-motion-gym[rl]" '
                          f"({error})") from error
    return torch


@dataclass(frozen=True)
class LearnedSpec:
    """What a trained network takes and gives, and its architecture (all JSON-ready).

    Attributes
    ----------
    dt : sample interval, s.
    channels : the m measured channels, in the order of a sample's entries.
    outputs : the k forecast quantities.
    horizons : (H,) forecast times, s (multiples of dt).
    input_mean, input_scale : (m,) normalisation of the channels, their units.
    output_mean, output_scale : (k,) normalisation of the outputs, their units.
    cell : "gru" or "lstm".
    hidden : units per recurrent layer.
    layers : recurrent layers.
    warmup_steps : samples fed before the first forecast is issued.
    """

    dt: float
    channels: tuple[str, ...]
    outputs: tuple[str, ...]
    horizons: tuple[float, ...]
    input_mean: tuple[float, ...]
    input_scale: tuple[float, ...]
    output_mean: tuple[float, ...]
    output_scale: tuple[float, ...]
    cell: str = "gru"
    hidden: int = 64
    layers: int = 1
    warmup_steps: int = 200

    def __post_init__(self) -> None:
        args.real_in("dt", self.dt, 0.0, low_open=True)
        object.__setattr__(self, "channels", args.names("channels", list(self.channels)))
        object.__setattr__(self, "outputs", args.names("outputs", list(self.outputs)))
        h, _ = args.horizon_steps(list(self.horizons), self.dt)
        object.__setattr__(self, "horizons", tuple(float(v) for v in h))
        args.choice("cell", self.cell, CELLS)
        args.integer_in("hidden", self.hidden, 1, 4096)
        args.integer_in("layers", self.layers, 1, 8)
        args.integer_in("warmup_steps", self.warmup_steps, 1)
        for name, n in (("input_mean", len(self.channels)), ("input_scale", len(self.channels)),
                        ("output_mean", len(self.outputs)), ("output_scale", len(self.outputs))):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (n,) or not np.all(np.isfinite(v)):
                raise ValueError(f"{name} must be {n} finite numbers, got {getattr(self, name)!r}")
            if name.endswith("scale") and np.any(v <= 0):
                raise ValueError(f"{name} must be positive, got {v.tolist()}")
            object.__setattr__(self, name, tuple(float(x) for x in v))

    @property
    def horizon_steps(self) -> np.ndarray:
        """(H,) horizons in samples."""
        return np.rint(np.asarray(self.horizons) / self.dt).astype(int)


def _network(spec: LearnedSpec) -> Any:
    """The torch module of ``spec``: recurrent cell, then a linear head to (H, k, 2)."""
    torch = _torch()
    nn = torch.nn

    class GaussianRecurrent(nn.Module):
        """(B, T, 2m) inputs -> mean, log-std (B, T, H, k) (normalised), and the final state."""

        def __init__(self) -> None:
            super().__init__()
            kind = nn.GRU if spec.cell == "gru" else nn.LSTM
            self.rnn = kind(2 * len(spec.channels), spec.hidden, spec.layers, batch_first=True)
            self.head = nn.Linear(spec.hidden, len(spec.horizons) * len(spec.outputs) * 2)

        def forward(self, x: Any, state: Any = None) -> tuple[Any, Any, Any]:
            z, state = self.rnn(x, state)
            out = self.head(z).reshape(*z.shape[:2], len(spec.horizons), len(spec.outputs), 2)
            return out[..., 0], out[..., 1].clamp(*LOG_STD_RANGE), state

    return GaussianRecurrent()


def gap_inputs(samples: np.ndarray, mean: np.ndarray, scale: np.ndarray,
               held: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Network inputs (..., T, 2m) float32 from samples (..., T, m) with NaN gaps.

    The first m inputs are the normalised samples with each gap filled by the channel's
    last measured value (``held`` (..., m) before the first sample, normalised; default 0,
    the training mean), the last m the gap flags (1 = missing). Also returns the held
    values after the last sample (..., m), to carry on with.
    """
    x = (np.asarray(samples, dtype=float) - mean) / scale
    missing = np.isnan(x)
    T = x.shape[-2]
    start = np.zeros(x.shape[:-2] + x.shape[-1:]) if held is None else np.asarray(held, dtype=float)
    # Forward fill along time: index of the last measured sample at or before t (-1: none yet).
    index = np.where(missing, -1, np.arange(T).reshape((T, 1)))
    last = np.maximum.accumulate(index, axis=-2)
    filled = np.take_along_axis(np.where(missing, 0.0, x), np.maximum(last, 0), axis=-2)
    filled = np.where(last < 0, start[..., None, :], filled)
    inputs = np.concatenate([filled, missing.astype(float)], axis=-1).astype(np.float32)
    return inputs, filled[..., -1, :] if T else start


class LearnedModel:
    """A trained network with its :class:`LearnedSpec` and the JSON record of its training.

    Parameters
    ----------
    spec : what the network takes and gives.
    network : the torch module built for spec (a GRU or LSTM and its head); None builds an untrained one.
    record : JSON-ready facts saved beside the weights (training data, settings, numbers).
    """

    def __init__(self, spec: LearnedSpec, network: Any = None, record: dict[str, Any] | None = None) -> None:
        if not isinstance(spec, LearnedSpec):
            raise TypeError(f"spec must be a LearnedSpec, got {type(spec).__name__}")
        self.spec = spec
        self.network = _network(spec) if network is None else network
        self.network.eval()
        self.record: dict[str, Any] = dict(record or {})

    def config(self) -> dict[str, Any]:
        """The JSON config saved beside the weights."""
        torch = _torch()
        return {"format": FORMAT, "format_version": FORMAT_VERSION, "spec": asdict(self.spec),
                "gaps": "last measured value held, one 0/1 gap flag per channel as input",
                "torch_version": torch.__version__, **self.record}

    def save(self, directory: Path | str) -> Path:
        """Write ``weights.pt`` and ``config.json`` into ``directory`` (each atomically)."""
        torch = _torch()
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        _write_file(directory / WEIGHTS_FILE, lambda tmp: torch.save(self.network.state_dict(), tmp))
        text = json.dumps(self.config(), indent=2) + "\n"
        _write_file(directory / CONFIG_FILE, lambda tmp: Path(tmp).write_text(text))
        return directory

    @classmethod
    def load(cls, directory: Path | str) -> "LearnedModel":
        """Read a directory written by :meth:`save` (FileNotFoundError / ValueError if unusable)."""
        torch = _torch()
        directory = Path(directory)
        config_path, weights_path = directory / CONFIG_FILE, directory / WEIGHTS_FILE
        for path in (config_path, weights_path):
            if not path.is_file():
                raise FileNotFoundError(f"learned predictor {directory}: {path.name} is missing (a trained "
                                        f"predictor is a directory with {CONFIG_FILE} and {WEIGHTS_FILE}; "
                                        "python scripts/train_learned_predictor.py makes one)")
        try:
            config = json.loads(config_path.read_text())
        except (OSError, json.JSONDecodeError) as error:
            raise ValueError(f"learned predictor {config_path}: not readable JSON ({error})") from None
        if not isinstance(config, dict) or config.get("format") != FORMAT:
            raise ValueError(f"learned predictor {config_path}: not a {FORMAT!r} config")
        if config.get("format_version") != FORMAT_VERSION:
            raise ValueError(f"learned predictor {config_path}: format_version {config.get('format_version')!r}, "
                             f"this code reads {FORMAT_VERSION}")
        try:
            spec = LearnedSpec(**config["spec"])
        except (KeyError, TypeError, ValueError) as error:
            raise ValueError(f"learned predictor {config_path}: bad spec ({error})") from None
        network = _network(spec)
        try:
            network.load_state_dict(torch.load(weights_path, map_location="cpu", weights_only=True))
        except (RuntimeError, OSError, EOFError, ValueError) as error:
            raise ValueError(f"learned predictor {weights_path}: weights do not match the config's "
                             f"architecture ({error})") from None
        record = {k: v for k, v in config.items() if k not in ("format", "format_version", "spec", "gaps",
                                                              "torch_version")}
        record["trained_with_torch"] = config.get("torch_version")
        return cls(spec, network, record)


class LearnedPredictor(Predictor):
    """The record-predictor interface around a :class:`LearnedModel`.

    Parameters
    ----------
    model : the trained network.
    horizons : a subset of the model's horizons, s (default all).
    outputs : a subset of the model's outputs (default all).

    ``update`` runs the cell over the samples it is given (one, or n in one pass) and
    carries its state; ``run`` makes one forward pass over the whole record (the same
    numbers as sample-by-sample updates to float32 round-off). The std
    is the network's predicted std. Forecasts are NaN until ``warmup_steps`` samples have
    been fed. Gaps: the last measured value is held and flagged (module docstring).
    ``outputs`` are generally not measured channels (the landing spot's z, vz, roll,
    pitch), so :meth:`truth` works only when they are.
    """

    def __init__(self, model: LearnedModel, horizons: Sequence[float] | np.ndarray | None = None,
                 outputs: Sequence[str] | None = None) -> None:
        if not isinstance(model, LearnedModel):
            raise TypeError(f"model must be a LearnedModel, got {type(model).__name__}")
        spec = model.spec
        super().__init__(spec.dt, spec.channels, spec.horizons if horizons is None else horizons,
                         spec.outputs if outputs is None else outputs)
        trained = np.asarray(spec.horizons)
        index = [int(np.argmin(np.abs(trained - h))) for h in self.horizons]
        wrong = [float(h) for h, i in zip(self.horizons, index) if abs(trained[i] - h) > 1e-6 * spec.dt]
        if wrong:
            raise ValueError(f"horizons {wrong} s are not among the model's trained horizons {list(spec.horizons)} s")
        missing = [o for o in self.outputs if o not in spec.outputs]
        if missing:
            raise ValueError(f"outputs {missing} are not among the model's outputs {list(spec.outputs)}")
        self.model = model
        self._h_index = np.array(index)
        self._o_index = np.array([spec.outputs.index(o) for o in self.outputs])
        self._in_mean, self._in_scale = np.array(spec.input_mean), np.array(spec.input_scale)
        self._out_mean, self._out_scale = np.array(spec.output_mean), np.array(spec.output_scale)
        self.warmup_steps = spec.warmup_steps
        self._reset()

    @classmethod
    def load(cls, path: Path | str, *, dt: float | None = None, channels: Sequence[str] | None = None,
             horizons: Sequence[float] | np.ndarray | None = None,
             outputs: Sequence[str] | None = None) -> "LearnedPredictor":
        """Load a saved model and check it is the one asked for.

        ``dt`` must equal the trained interval and ``channels`` the trained channels in
        order (a ValueError names both otherwise); ``horizons`` and ``outputs`` may be
        subsets of the trained ones. None: the model's.
        """
        model = LearnedModel.load(path)
        spec = model.spec
        if dt is not None and abs(args.real_in("dt", dt, 0.0, low_open=True) - spec.dt) > 1e-9 * spec.dt:
            raise ValueError(f"dt = {dt!r} s does not match the model in {path}, trained at dt = {spec.dt:g} s")
        if channels is not None and tuple(args.names("channels", channels)) != spec.channels:
            raise ValueError(f"channels = {list(channels)!r} do not match the model in {path}, trained on "
                             f"channels {list(spec.channels)} (same names, same order)")
        return cls(model, horizons, outputs)

    def _reset(self) -> None:
        self._state: Any = None
        self._held = np.zeros(self.n_channels)
        nan = np.full((len(self.horizons), self.n_outputs), np.nan)
        self._last = Forecast(nan, nan.copy())

    def _decode(self, mean: Any, log_std: Any) -> Forecast:
        """Network outputs (..., H_model, k_model) -> this predictor's (..., H, k) in output units."""
        mean = mean.double().numpy()[..., self._h_index, :][..., self._o_index]
        std = log_std.double().exp().numpy()[..., self._h_index, :][..., self._o_index]
        scale, offset = self._out_scale[self._o_index], self._out_mean[self._o_index]
        return Forecast(mean * scale + offset, std * scale)

    def _step(self, y: np.ndarray) -> None:
        self._feed(y[None])

    def _feed(self, samples: np.ndarray) -> tuple[Any, Any]:
        """Run the cell over samples (n, m) from the current state; keep the last forecast.
        Returns the network's mean and log-std (1, n, H, k) for every sample."""
        torch = _torch()
        x, self._held = gap_inputs(samples, self._in_mean, self._in_scale, self._held)
        with torch.no_grad():
            mean, log_std, self._state = self.model.network(torch.from_numpy(x[None]), self._state)
        self._last = self._decode(mean[0, -1], log_std[0, -1])
        return mean, log_std

    def update(self, y: np.ndarray | Sequence[float]) -> None:
        """Feed one sample (m,) or n consecutive samples (n, m), n in one forward pass; NaN = gap."""
        samples = self._samples("y", y, allow_1d=True)
        if len(samples):
            self._feed(samples)
            self.steps_seen += len(samples)

    def forecast(self) -> Forecast:
        """Mean and std (H, k), NaN until warmup_steps samples have been fed."""
        if self.steps_seen < self.warmup_steps:
            nan = np.full((len(self.horizons), self.n_outputs), np.nan)
            return Forecast(nan, nan.copy())
        return Forecast(self._last.mean.copy(), self._last.std.copy())

    def run(self, record: np.ndarray) -> Forecast:
        """Reset, then forecast after every sample of ``record`` (T, m) in one forward pass."""
        samples = self._samples("record", record, allow_1d=False)
        self.reset()
        shape = (len(samples), len(self.horizons), self.n_outputs)
        if len(samples) == 0:
            return Forecast(np.empty(shape), np.empty(shape))
        mean, log_std = self._feed(samples)
        out = self._decode(mean[0], log_std[0])
        self.steps_seen = len(samples)
        early = min(self.warmup_steps - 1, len(samples))
        out.mean[:early] = np.nan
        out.std[:early] = np.nan
        return out


def _gap_mask(rng: np.random.Generator, shape: tuple[int, int, int], rate: float, mean_length: float) -> np.ndarray:
    """Random gaps (B, T, m) True = missing: each channel misses ``rate`` of its samples on
    average, in runs of geometric length with mean ``mean_length`` samples."""
    B, T, m = shape
    mask = np.zeros(shape, dtype=bool)
    if rate <= 0.0:
        return mask
    starts = rng.random(shape) < rate / mean_length
    lengths = rng.geometric(1.0 / mean_length, size=shape)
    for b, t, c in zip(*np.nonzero(starts)):
        mask[b, t:t + lengths[b, t, c], c] = True
    return mask


def _check_records(name: str, value: Any, width: int | None) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim != 3 or (width is not None and a.shape[2] != width):
        want = f"(R, T, {width})" if width is not None else "(R, T, n)"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    return a


def train_network(inputs: np.ndarray, targets: np.ndarray, *, dt: float, channels: Sequence[str],
                  outputs: Sequence[str], horizons: Sequence[float] | np.ndarray, cell: str = "gru",
                  hidden: int = 64, layers: int = 1, warmup_steps: int = 200, window_steps: int = 600,
                  batch: int = 32, iterations: int = 1000, learning_rate: float = 3e-3, gap_rate: float = 0.0,
                  gap_length: float = 10.0, seed: int = 0, progress: bool = False,
                  callback: Callable[[int, float], None] | None = None,
                  record: dict[str, Any] | None = None) -> LearnedModel:
    """Train a network on R records: measured ``inputs`` (R, T, m) -> true ``targets`` (R, T, k).

    The target of horizon h issued after sample t is ``targets[r, t + h / dt]``. Each
    iteration draws ``batch`` windows of ``warmup_steps + window_steps`` samples (and the
    targets beyond), runs the network from a zero state over each and scores the Gaussian
    NLL of the forecasts after the first ``warmup_steps`` (as the predictor issues them);
    Adam with ``learning_rate`` decayed along a cosine, gradients clipped at norm 1.
    ``gap_rate`` > 0 injects gaps (a fraction of the inputs, runs of mean ``gap_length``
    samples) afresh in each window. Scales are the training data's mean and std per channel
    and output. Every draw comes from ``seed`` (numpy Generator and torch.manual_seed), so
    a run repeats exactly on the same machine and torch version. ``inputs`` may hold NaN
    (gaps); ``targets`` must be finite.
    """
    torch = _torch()
    channels, outputs = args.names("channels", channels), args.names("outputs", outputs)
    inputs = _check_records("inputs", inputs, len(channels))
    targets = _check_records("targets", targets, len(outputs))
    if inputs.shape[:2] != targets.shape[:2]:
        raise ValueError(f"inputs {inputs.shape} and targets {targets.shape} must have the same (R, T)")
    if not np.all(np.isfinite(targets)):
        raise ValueError("targets must be finite (they are the truth)")
    seed = args.integer_in("seed", seed, 0)
    iterations = args.integer_in("iterations", iterations, 1)
    batch = args.integer_in("batch", batch, 1)
    window_steps = args.integer_in("window_steps", window_steps, 1)
    learning_rate = args.real_in("learning_rate", learning_rate, 0.0, 1.0, low_open=True)
    gap_rate = args.real_in("gap_rate", gap_rate, 0.0, 0.5)
    gap_length = args.real_in("gap_length", gap_length, 1.0)
    in_mean, in_scale = np.nanmean(inputs, axis=(0, 1)), np.nanstd(inputs, axis=(0, 1))
    out_mean, out_scale = targets.mean(axis=(0, 1)), targets.std(axis=(0, 1))
    spec = LearnedSpec(dt=dt, channels=channels, outputs=outputs, horizons=tuple(np.atleast_1d(horizons)),
                       input_mean=tuple(in_mean), input_scale=tuple(np.maximum(in_scale, 1e-12)),
                       output_mean=tuple(out_mean), output_scale=tuple(np.maximum(out_scale, 1e-12)),
                       cell=cell, hidden=hidden, layers=layers, warmup_steps=warmup_steps)
    steps = spec.horizon_steps
    R, T, _ = inputs.shape
    span = warmup_steps + window_steps
    if T < span + steps.max():
        raise ValueError(f"records of T = {T} samples are too short for warmup_steps + window_steps + the "
                         f"longest horizon = {span + int(steps.max())} samples")
    rng = np.random.default_rng(seed)
    torch.manual_seed(seed)
    model = LearnedModel(spec)
    net = model.network
    net.train()
    optimiser = torch.optim.Adam(net.parameters(), lr=learning_rate)
    schedule = torch.optim.lr_scheduler.LambdaLR(
        optimiser, lambda i: 0.5 * (1.0 + math.cos(math.pi * min(i, iterations) / iterations)))
    y_scaled = (targets - out_mean) / spec.output_scale
    offsets = np.arange(span)
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=iterations, desc="training", unit="it")
    losses = []
    for it in range(iterations):
        r = rng.integers(0, R, batch)
        t0 = rng.integers(0, T - span - steps.max() + 1, batch)
        window = inputs[r[:, None], t0[:, None] + offsets[None, :]]                       # (B, span, m)
        window = np.where(_gap_mask(rng, window.shape, gap_rate, gap_length), np.nan, window)
        x, _ = gap_inputs(window, in_mean, spec.input_scale)
        times = t0[:, None, None] + offsets[None, warmup_steps:, None] + steps[None, None, :]   # (B, W, H)
        target = y_scaled[r[:, None, None], times]                                         # (B, W, H, k)
        mean, log_std, _ = net(torch.from_numpy(x))
        mean, log_std = mean[:, warmup_steps:], log_std[:, warmup_steps:]
        z = (torch.from_numpy(target.astype(np.float32)) - mean) * torch.exp(-log_std)
        loss = (log_std + 0.5 * z**2).mean() + 0.5 * math.log(2 * math.pi)
        optimiser.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(net.parameters(), 1.0)
        optimiser.step()
        schedule.step()
        losses.append(loss.item())
        if callback is not None:
            callback(it, losses[-1])
        if bar is not None:
            bar.update(1)
            if it % 20 == 0:
                bar.set_postfix(nll=f"{np.mean(losses[-20:]):.3f}")
    if bar is not None:
        bar.close()
    net.eval()
    model.record = {**(record or {}), "training": {
        "seed": seed, "iterations": iterations, "batch": batch, "window_steps": window_steps,
        "learning_rate": learning_rate, "schedule": "cosine", "gradient_clip": 1.0, "gap_rate": gap_rate,
        "gap_length": gap_length, "records": R, "record_steps": T,
        "final_nll": float(np.mean(losses[-max(1, iterations // 20):]))}}
    return model


@dataclass
class Scores:
    """Forecast scores per horizon and output (H, k): rms error, rms truth, NLL, coverage."""

    rms_error: np.ndarray
    rms_truth: np.ndarray
    nll: np.ndarray
    coverage_1sd: np.ndarray
    count: np.ndarray = field(repr=False)

    @property
    def error_pct(self) -> np.ndarray:
        """(H, k) rms error as % of the rms truth (the papers' measure)."""
        return 100.0 * self.rms_error / self.rms_truth


def score(forecasts: Sequence[Forecast], truths: Sequence[np.ndarray], output_scale: np.ndarray) -> Scores:
    """Scores of forecasts (each mean, std (T, H, k)) against aligned truths (T, H, k).

    Rows where the forecast or the truth is NaN are left out. ``nll`` is the mean Gaussian
    NLL of the truth in units of ``output_scale`` (k,) (what training minimises);
    ``rms_truth`` the rms of the truth itself (zero-mean motion: its std).
    """
    scale = np.asarray(output_scale, dtype=float)
    sums = None
    for f, x in zip(forecasts, truths):
        ok = np.isfinite(f.mean) & np.isfinite(f.std) & np.isfinite(x)
        err = np.where(ok, x - f.mean, 0.0)
        log_s = np.log(np.where(ok, f.std, 1.0) / scale)
        nll = np.where(ok, log_s + 0.5 * (err / np.where(ok, f.std, 1.0)) ** 2 + 0.5 * np.log(2 * np.pi), 0.0)
        part = np.stack([err**2, np.where(ok, x, 0.0) ** 2, nll, ok & (np.abs(err) < f.std), ok]).sum(axis=1)
        sums = part if sums is None else sums + part
    assert sums is not None, "score needs at least one forecast"
    n = np.maximum(sums[4], 1)
    return Scores(np.sqrt(sums[0] / n), np.sqrt(sums[1] / n), sums[2] / n, sums[3] / n, sums[4])
