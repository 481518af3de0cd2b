"""The motion groups the studies and the command line build: their outputs, cases and models.

A *group* names a set of motions and the vessel model that produces them:
``heave-pitch`` and ``sway-roll-yaw`` (the DD-963 of the papers), ``semisub`` (the
generic semi-submersible) and ``relative`` (ship deck spot minus the rig's hook).
Each has the papers' speed and heading as its default case (OTC 4388 appendix).
"""

from __future__ import annotations

from ship_env.sea import SeaState, papers_sea_filter
from ship_env.vessels.presets import DATA_PRESETS, PRESETS, check_vessel, data_vessel_model
from ship_env.vessels.dd963 import heave_pitch_model, sway_roll_yaw_model
from ship_env.vessels.relative import relative_motion_model
from ship_env.vessels.semisub import semisub_heave_pitch_model

DT = 0.1  # s: sampling step of the studies' filters and Monte Carlo records
#: The vessel the papers' studies use (and reproduce the papers with).
PAPERS_VESSEL = "dd963-papers"

GROUPS: dict[str, tuple[str, ...]] = {
    "heave-pitch": ("heave", "pitch"),
    "sway-roll-yaw": ("sway", "roll", "yaw"),
    # The semi-submersible's heave-pitch (OTC 4388's closing section) and the crane's
    # relative motion: deck spot minus hook, with the two points' own motions beside it.
    "semisub": ("heave", "pitch"),
    "relative": ("relative_z", "ship_spot_z", "rig_hook_z"),
}
# The papers' cases (OTC 4388 appendix): 21 ft/s in head seas, 15.5 ft/s at 45 deg off the bow.
GROUP_DEFAULTS: dict[str, dict[str, float]] = {
    "heave-pitch": {"speed": 21 * 0.3048, "heading": 180.0},
    "sway-roll-yaw": {"speed": 15.5 * 0.3048, "heading": 135.0},
    "semisub": {"speed": 0.0, "heading": 180.0},  # moored; waves along the pontoons
    "relative": {"speed": 0.0, "heading": 135.0},  # ship alongside, both 45 deg off the waves
}
# Measured channels when the user asks for "the group's motions".
DEFAULT_MEASURED: dict[str, tuple[str, ...]] = {
    "heave-pitch": ("heave", "pitch"),
    "sway-roll-yaw": ("sway", "roll", "yaw"),
    "semisub": ("heave", "pitch"),
    "relative": ("ship_spot_z", "rig_hook_z"),
}


def group_case(group: str, speed: float | None = None, heading: float | None = None) -> tuple[float, float]:
    """(speed m/s, heading deg) for a group, None meaning the group's papers' case (GROUP_DEFAULTS)."""
    if group not in GROUPS:
        raise ValueError(f"group must be one of {sorted(GROUPS)}, got {group!r}")
    defaults = GROUP_DEFAULTS[group]
    return (defaults["speed"] if speed is None else float(speed),
            defaults["heading"] if heading is None else float(heading))


def build_model(group: str, sea: SeaState, speed: float | None = None, heading: float | None = None,
                sea_filter=None, vessel: str = PAPERS_VESSEL):
    """The group's VesselModel (or RelativeMotionModel for "relative"); speed/heading default per GROUP_DEFAULTS.

    ``sea_filter`` (a LinearModel) replaces the sea filter built for ``sea`` (not for "relative").
    ``vessel``: the papers' DD-963 (default, the studies' own), or a data vessel
    (:mod:`ship_env.vessels.presets`: "dd963", "s175" or a file) for the groups
    "heave-pitch" and "sway-roll-yaw": its model has the group's motions, with the
    least-squares sea filter unless ``sea_filter`` is given.
    """
    speed, heading = group_case(group, speed, heading)
    vessel = check_vessel(vessel)
    if vessel != PAPERS_VESSEL:
        model_family = vessel in PRESETS and vessel not in DATA_PRESETS   # e.g. "semisub"
        if group not in ("heave-pitch", "sway-roll-yaw") or model_family:
            raise ValueError(f"vessel = {vessel!r} is not valid with group = {group!r}: data vessels "
                             f"({', '.join(DATA_PRESETS)} or a file) take the groups heave-pitch and sway-roll-yaw; "
                             "the semisub and relative groups are their own models")
        return data_vessel_model(vessel, sea, speed, heading, sea_filter_model=sea_filter, motions=GROUPS[group])
    if group == "semisub":
        return semisub_heave_pitch_model(sea, heading=heading, speed=speed, sea_filter=sea_filter)
    if group == "relative":
        if sea_filter is not None:
            raise ValueError("sea_filter: the relative group builds its own shared sea filter")
        return relative_motion_model(sea, heading, ship_speed=speed)
    builder = heave_pitch_model if group == "heave-pitch" else sway_roll_yaw_model
    return builder(sea, speed=speed, heading=heading, sea_filter=sea_filter)


def group_vessel(group: str, sea: SeaState, speed: float | None = None, heading: float | None = None,
                 single_peak: bool = False, filter_sea: SeaState | None = None, filter_heading: float | None = None,
                 vessel: str = PAPERS_VESSEL):
    """The group's VesselModel for ``sea`` at ``speed`` (m/s) and ``heading`` (deg).

    ``single_peak`` forces one six-state sea filter on a double-peaked sea. ``filter_sea`` /
    ``filter_heading`` put the sea filter of another sea (or heading) in front of this ship
    model: the ship's coefficients stay those built for ``sea`` while the waves are another
    sea's -- the "sea-only" truth that isolates the spectrum from the ship's sea-dependent
    coefficients.
    """
    if not single_peak and filter_sea is None and filter_heading is None:
        return build_model(group, sea, speed, heading, vessel=vessel)
    speed, heading = group_case(group, speed, heading)
    sea_filter = papers_sea_filter(sea if filter_sea is None else filter_sea, speed,
                                   heading if filter_heading is None else filter_heading, single_peak=single_peak)
    return build_model(group, sea, speed, heading, sea_filter=sea_filter, vessel=vessel)
