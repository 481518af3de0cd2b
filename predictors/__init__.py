"""State estimation and motion forecasting for linear models driven by white noise.

Depends only on numpy, scipy and filterpy, and takes plain matrices, so it
forecasts a real ship's measured motion as well as a simulated one.

Record predictors (:mod:`predictors.interface`: feed samples, read forecast means and
stds at chosen horizons): :class:`~predictors.baselines.Persistence`,
:class:`~predictors.baselines.Sinusoid`, :class:`~predictors.autoregressive.Autoregressive`,
:class:`~predictors.statespace.KalmanAdapter` (a
:class:`~predictors.forecast.KalmanPredictor`) and
:class:`~predictors.statespace.IdentifiedKalman` (a model identified from the record) and
:class:`~predictors.learned.LearnedPredictor` (a GRU trained on simulated records; needs torch).

Model: x' = A x + B w1 (unit white noise; intensity BBt = B B'), sampled every
dt s with exact discretization, measured as y_k = H x_k + v_k, v_k ~ N(0, R).
"""

from .adaptive import AdaptivePredictor
from .autoregressive import ARModel, Autoregressive, fit_ar
from .baselines import Persistence, Sinusoid
from .curves import (
    mismatched_error_pct,
    monte_carlo_error_pct,
    predictable_horizon,
    theoretical_error_pct,
)
from .discretize import discretize, van_loan
from .forecast import Forecaster, KalmanPredictor
from .interface import Forecast, PastErrors, Predictor
from .kalman import StartupSchedule, SteadyStateKalman, TimeVaryingKalman
from .learned import LearnedModel, LearnedPredictor
from .modal import UpCrossingEstimator
from .statespace import DiscreteForecaster, IdentifiedKalman, KalmanAdapter

__all__ = [
    "ARModel",
    "AdaptivePredictor",
    "Autoregressive",
    "DiscreteForecaster",
    "Forecast",
    "Forecaster",
    "IdentifiedKalman",
    "KalmanAdapter",
    "KalmanPredictor",
    "LearnedModel",
    "LearnedPredictor",
    "PastErrors",
    "Persistence",
    "Predictor",
    "Sinusoid",
    "StartupSchedule",
    "SteadyStateKalman",
    "TimeVaryingKalman",
    "UpCrossingEstimator",
    "discretize",
    "fit_ar",
    "mismatched_error_pct",
    "monte_carlo_error_pct",
    "predictable_horizon",
    "theoretical_error_pct",
    "van_loan",
]
