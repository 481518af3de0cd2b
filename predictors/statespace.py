"""Kalman predictors behind the record interface: a given model, or one identified from the record.

:class:`KalmanAdapter` runs an existing :class:`~predictors.forecast.KalmanPredictor`
(a ship model's steady-state filter) unchanged; :class:`~predictors.statespace.IdentifiedKalman` identifies
a state-space model from the first minutes of a record that has no ship model, then
runs a steady-state Kalman filter on it.

Gaps: a sample with any channel missing is not used (the filter predicts without a
measurement update) and the estimate's error covariance is propagated exactly through
the gap and back through the fixed-gain updates after it
(``P <- (I - K H)(Ad P Ad' + Qd)(I - K H)' + K R K'``), so the std after a gap is the
filter's true one until it is back at its steady value. Before the first measured
sample the forecast is NaN.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import _arguments as args
from .autoregressive import CRITERIA, MAX_ORDER_LIMIT, ARModel, fit_ar
from .forecast import KalmanPredictor
from .interface import Forecast, Predictor
from .kalman import StartupSchedule, SteadyStateKalman

# A tracked covariance this close (relative to the steady one's scale) to the filter's
# own is the filter's own again: its std table is used from then on.
_BACK_TO_TABLE_RTOL = 1e-9

#: Measurement-noise variance of the identified model, as a fraction of each channel's
#: variance: the VAR already models the measurement as it is (sensor noise included), so
#: R only keeps the Riccati equation well posed.
IDENTIFIED_R_FRACTION = 1e-6


class _StateSpacePredictor(Predictor):
    """A steady-state (optionally start-up scheduled) filter with forecasts, fed sample by sample.

    Subclasses call ``_bind`` with the filter, and implement ``_mean_and_table_std`` and
    ``_std_for``.
    """

    def _bind(self, kalman_filter: SteadyStateKalman, startup: StartupSchedule | None,
              input_offset: np.ndarray, output_offset: np.ndarray) -> None:
        self._filter = kalman_filter
        self._startup = startup
        self._input_offset = input_offset
        self._output_offset = output_offset
        self._identity = np.eye(kalman_filter.n_states)

    def _reset_state(self) -> None:
        self._x = np.zeros(self._filter.n_states)
        self._updates = 0                    # measurement updates since the reset
        self._P: np.ndarray | None = None    # None: the covariance is the filter's table value

    def _table_covariance(self) -> np.ndarray:
        if self._startup is not None:
            return self._startup.P_post_all[self._startup.index(self._updates - 1)]
        return self._filter.P_post

    def _filter_step(self, y: np.ndarray) -> None:
        f = self._filter
        if np.isnan(y).any():
            if self._updates == 0:
                return                       # nothing to predict from yet
            P = self._table_covariance() if self._P is None else self._P
            self._x = f.predict(self._x)
            self._P = f.Ad @ P @ f.Ad.T + f.Qd
            return
        y = y - self._input_offset
        if self._startup is not None:
            gain = self._startup.gains[self._startup.index(self._updates)]
            self._x = self._startup.step(self._x, y, self._updates)
        else:
            gain = f.K
            self._x = f.step(self._x, y)
        self._updates += 1
        if self._P is not None:
            prior = f.Ad @ self._P @ f.Ad.T + f.Qd
            I_KH = self._identity - gain @ f.H
            P = I_KH @ prior @ I_KH.T + gain @ f.R @ gain.T
            table = self._table_covariance()
            scale = max(float(np.max(np.abs(table))), np.finfo(float).tiny)
            self._P = None if np.max(np.abs(P - table)) <= _BACK_TO_TABLE_RTOL * scale else P

    def forecast(self) -> Forecast:
        """Mean and std (H, k) of the outputs at t + horizons."""
        shape = (len(self.horizons), self.n_outputs)
        if self._updates == 0:
            return Forecast(np.full(shape, np.nan), np.full(shape, np.nan))
        mean, std = self._mean_and_table_std()
        if self._P is not None:
            std = self._std_for(self._P)
        return Forecast(mean + self._output_offset, std)

    def _mean_and_table_std(self) -> tuple[np.ndarray, np.ndarray]:
        """(H, k) forecast of the current estimate, and its std if the covariance is the table's."""
        raise NotImplementedError

    def _std_for(self, P: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class KalmanAdapter(_StateSpacePredictor):
    """An existing :class:`~predictors.forecast.KalmanPredictor` behind the record interface.

    Parameters
    ----------
    predictor : the filter and forecaster of a model (its ``dt`` and ``horizons`` are the
        adapter's; horizons must be multiples of dt).
    channels : names of its m measurements (rows of its ``H``).
    outputs : names of its k forecast outputs (rows of its ``C_out``); default the
        forecaster's ``output_names``.

    Each sample is one ``predictor.step`` (with ``steps_since_reset`` if the predictor was
    built with ``startup=True``) and each forecast ``predictor.forecast``: on gap-free
    records the outputs are exactly the predictor's. Gaps: see the module docstring.
    """

    def __init__(self, predictor: KalmanPredictor, channels: Sequence[str],
                 outputs: Sequence[str] | None = None) -> None:
        if not isinstance(predictor, KalmanPredictor):
            raise TypeError(f"predictor must be a KalmanPredictor, got {type(predictor).__name__}")
        forecaster = predictor.forecaster
        if outputs is None:
            if forecaster.output_names is None:
                raise ValueError("outputs must name the predictor's C_out rows: its forecaster "
                                 "has no output_names")
            outputs = forecaster.output_names
        super().__init__(predictor.dt, channels, forecaster.horizons, outputs)
        if self.n_channels != predictor.filter.n_measurements:
            raise ValueError(f"channels must name the predictor's {predictor.filter.n_measurements} "
                             f"measurements, got {len(self.channels)}: {list(self.channels)}")
        if self.n_outputs != forecaster.n_outputs:
            raise ValueError(f"outputs must name the predictor's {forecaster.n_outputs} outputs, "
                             f"got {len(self.outputs)}: {list(self.outputs)}")
        self.predictor = predictor
        self._bind(predictor.filter, predictor.startup, np.zeros(self.n_channels), np.zeros(self.n_outputs))
        self._reset()

    def _reset(self) -> None:
        self._reset_state()

    def _step(self, y: np.ndarray) -> None:
        self._filter_step(y)

    def _mean_and_table_std(self) -> tuple[np.ndarray, np.ndarray]:
        steps = None if self.predictor.startup is None else self._updates - 1
        return self.predictor.forecast(self._x, steps)

    def _std_for(self, P: np.ndarray) -> np.ndarray:
        return self.predictor.forecaster.std_for(P)


class DiscreteForecaster:
    """Forecasts ``C_out Ad^s x`` of a discrete model at horizons of s samples.

    Error covariance ``C_out (Ad^s P Ad^s' + sum_{j<s} Ad^j Qd Ad^j') C_out'`` for an
    estimate of error covariance P. Ad (n, n), Qd (n, n), C_out (k, n), steps (H,) ints.
    """

    def __init__(self, Ad: np.ndarray, Qd: np.ndarray, C_out: np.ndarray, steps: np.ndarray) -> None:
        n = Ad.shape[0]
        s_max = int(np.max(steps))
        powers, noise = [np.eye(n)], [np.zeros((n, n))]
        for _ in range(s_max):
            noise.append(Ad @ noise[-1] @ Ad.T + Qd)       # sum_{j<s} Ad^j Qd Ad^j', by recursion
            powers.append(Ad @ powers[-1])
        self.C_out = C_out
        self.transition = np.stack(powers)[steps]                                       # (H, n, n)
        self.noise = np.stack(noise)[steps]
        self._M_T = np.ascontiguousarray((C_out @ self.transition).reshape(-1, n).T)   # (n, H k)
        self._shape = (len(steps), C_out.shape[0])

    def mean(self, x: np.ndarray) -> np.ndarray:
        """(H, k) forecasts from the estimate x (n,)."""
        return (x @ self._M_T).reshape(self._shape)

    def std_for(self, P: np.ndarray) -> np.ndarray:
        """(H, k) forecast-error std for an estimate of error covariance P (n, n)."""
        cov = self.transition @ P @ np.swapaxes(self.transition, 1, 2) + self.noise
        var = np.diagonal(self.C_out @ cov @ self.C_out.T, axis1=1, axis2=2)
        return np.sqrt(np.clip(var, 0.0, None))


class IdentifiedKalman(_StateSpacePredictor):
    """A Kalman predictor on a model identified from the record's first minutes.

    Parameters
    ----------
    dt, channels, horizons, outputs : as :class:`~predictors.interface.Predictor`
        (``outputs`` a subset of the channels).
    identify_seconds : length of the record's start the model is identified from, s.
    max_order, criterion : the VAR's highest order and its order criterion
        (:func:`~predictors.autoregressive.fit_ar`).

    Identification: the first ``identify_seconds`` of samples (all channels) are fitted
    by a vector autoregression ``y_t - mu = sum_{k<=p} Phi_k (y_{t-k} - mu) + e_t``,
    ``e_t ~ N(0, Sigma)``, by least squares (:func:`~predictors.autoregressive.fit_ar`;
    rows with gaps left out), its order p chosen by AIC or BIC up to ``max_order``. It
    is written in companion form: state ``x_t = [y_t - mu, ..., y_{t-p+1} - mu]``
    (n = p m), ``Ad`` the companion matrix, ``Qd = E_1 Sigma E_1'``, measurement
    ``H = E_1'`` (the newest block) with ``R = IDENTIFIED_R_FRACTION`` times each
    channel's variance (the VAR models the measurement as recorded, noise included; R
    only keeps the Riccati equation well posed). A steady-state Kalman filter on that
    model then runs from the record's start (the identification samples too) and
    forecasts ``H Ad^s x + mu``, with the Riccati error covariance as its std. The model
    is not refitted. Until the identification window is complete the forecast is NaN.
    Gaps: see the module docstring.
    """

    def __init__(self, dt: float, channels: Sequence[str], horizons: Sequence[float] | np.ndarray,
                 outputs: Sequence[str] | None = None, *, identify_seconds: float = 180.0,
                 max_order: int = 30, criterion: str = "aic") -> None:
        super().__init__(dt, channels, horizons, outputs)
        self._columns = self._require_channel_outputs()
        self.max_order = args.integer_in("max_order", max_order, 1, MAX_ORDER_LIMIT)
        self.criterion = args.choice("criterion", criterion, CRITERIA)
        needed = self.max_order * (3 * self.n_channels + 1) + 1
        self.identify_seconds = args.real_in("identify_seconds", identify_seconds, needed * self.dt)
        self._identify_steps = int(round(self.identify_seconds / self.dt))
        self._reset()

    def _reset(self) -> None:
        self._samples_so_far = np.full((self._identify_steps, self.n_channels), np.nan)
        self.model: ARModel | None = None
        #: The identified discrete model (Ad, Qd, H, R); None until identified.
        self.state_space: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        self._updates = 0

    def _step(self, y: np.ndarray) -> None:
        if self.model is not None:
            self._filter_step(y)
            return
        self._samples_so_far[self.steps_seen] = y
        if self.steps_seen + 1 == self._identify_steps:
            self._identify(self._samples_so_far)
            for row in self._samples_so_far:
                self._filter_step(row)

    def _identify(self, samples: np.ndarray) -> None:
        model = fit_ar(samples[None], self.max_order, self.criterion)
        if not model.fitted[0]:
            raise ValueError(f"the first identify_seconds = {self.identify_seconds:g} s of the record "
                             f"have {int(model.n_samples[0])} gap-free rows of {self.max_order + 1} "
                             f"samples; identifying a VAR up to max_order = {self.max_order} needs "
                             f">= {3 * self.max_order * self.n_channels + 1}")
        m, p = self.n_channels, int(model.order[0])
        n = p * m
        Ad = model.companion()[0][:n, :n]
        Qd = np.zeros((n, n))
        Qd[:m, :m] = model.noise_covariance[0]
        H = np.eye(m, n)
        variance = np.nanvar(samples, axis=0)
        R = np.diag(IDENTIFIED_R_FRACTION * np.maximum(variance, np.finfo(float).tiny))
        self.model = model
        self.state_space = (Ad, Qd, H, R)
        kalman_filter = SteadyStateKalman(Ad, Qd, H, R)
        self._forecaster = DiscreteForecaster(Ad, Qd, H[self._columns], self.horizon_steps)
        self._steady_std = self._forecaster.std_for(kalman_filter.P_post)
        self._bind(kalman_filter, None, model.mean[0], model.mean[0][self._columns])
        self._reset_state()

    def forecast(self) -> Forecast:
        """Mean and std (H, k) at t + horizons; NaN until the model is identified."""
        if self.model is None:
            shape = (len(self.horizons), self.n_outputs)
            return Forecast(np.full(shape, np.nan), np.full(shape, np.nan))
        return super().forecast()

    def _mean_and_table_std(self) -> tuple[np.ndarray, np.ndarray]:
        return self._forecaster.mean(self._x), self._steady_std

    def _std_for(self, P: np.ndarray) -> np.ndarray:
        return self._forecaster.std_for(P)
