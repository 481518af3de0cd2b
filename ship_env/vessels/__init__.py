"""Vessel layer: ship particulars, hydrodynamics and the DD-963 motion models.

Build a model with :func:`heave_pitch_model`, :func:`sway_roll_yaw_model` or
:func:`six_dof_model`; each returns a :class:`VesselModel` (rational state-space model
driven by unit white noise through a sea filter, plus the exact frequency response).
"""

from ship_env.vessels.dd963 import SPEED_RANGE, heave_pitch_model, six_dof_model, sway_roll_yaw_model
from ship_env.vessels.model import MOTION_NAMES, ShipDynamics, VesselModel
from ship_env.vessels.particulars import DD963, FT, ShipParticulars

__all__ = [
    "DD963",
    "FT",
    "MOTION_NAMES",
    "SPEED_RANGE",
    "ShipDynamics",
    "ShipParticulars",
    "VesselModel",
    "heave_pitch_model",
    "six_dof_model",
    "sway_roll_yaw_model",
]
