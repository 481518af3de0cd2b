"""The vessels a user can name (``vessel="dd963"``) or bring (``vessel="path/to/file.json"``).

=================  ======================================================================
preset             what it is
=================  ======================================================================
``dd963``          the DD-963 from a BEM database of a Wigley hull with its main
                   dimensions (Capytaine 3.0, zero speed; ``scripts/make_dd963_database.py``)
``dd963-papers``   the papers' DD-963 (Triantafyllou & Bodson 1982, Triantafyllou &
                   Athans 1981; docs/model.md): kept to reproduce the papers
``s175``           the ITTC S-175 container ship from the MSS ShipX data (zero speed)
``semisub``        the generic twin-pontoon semi-submersible (moored: speed 0)
=================  ======================================================================

A path names a vessel file in a format :func:`ship_env.vessels.readers.read_vessel`
reads; its main dimensions come from the file's ``metadata`` (``main_dimensions`` or
``hull``: ``length``, ``beam``, ``draft`` in m).
"""

from __future__ import annotations

import functools
from importlib import resources
from pathlib import Path
from typing import Any

from ship_env.sea import SeaState, sea_filter
from ship_env.vessels.database import HydroDatabase, packaged
from ship_env.vessels.dd963 import six_dof_model
from ship_env.vessels.readers import read_mss, read_vessel
from ship_env.vessels.semisub import semisub_model
from ship_env.vessels.vessel import Vessel, VesselSize

__all__ = ["DATA_PRESETS", "PRESETS", "check_vessel", "data_vessel", "data_vessel_model", "vessel_model"]

PRESETS: dict[str, str] = {
    "dd963": "DD-963, BEM database of a Wigley hull with its main dimensions (Capytaine 3.0, zero speed)",
    "dd963-papers": "DD-963 as the papers built it (OTC 4388, 1981 heave-pitch paper; docs/model.md)",
    "s175": "ITTC S-175 container ship, ShipX strip theory (Marine Systems Simulator data, zero speed)",
    "semisub": "generic twin-pontoon semi-submersible (moored, speed 0; docs/semisub.md)",
}
#: Presets that are hydrodynamic data (the others are the papers' rational model families).
DATA_PRESETS = ("dd963", "s175")
#: The rational sea filter's order for data vessels: a least-squares fit of the encounter
#: spectrum (sea.fit_sea_filter; L1 error 0.01-0.03), not the papers' broad six-state filter.
SEA_FILTER_ORDER = 6


def check_vessel(spec: Any) -> str:
    """``spec`` if it is a preset name or an existing vessel file; else ValueError/TypeError naming it."""
    if not isinstance(spec, (str, Path)):
        raise TypeError(f"vessel must be a preset name or a file path, got {spec!r} ({type(spec).__name__})")
    text = str(spec)
    if text in PRESETS:
        return text
    path = Path(text)
    if path.suffix.lower() in (".json", ".mat", ".nc"):
        if not path.is_file():
            raise ValueError(f"vessel = {text!r}: no such file")
        return str(path)
    raise ValueError(f"vessel = {text!r} is not valid; choose one of {list(PRESETS)} or a .json/.nc/.mat vessel file")


def _size_from_metadata(db: HydroDatabase, where: str) -> VesselSize:
    for key in ("main_dimensions", "hull", "mss_main"):
        dims = db.metadata.get(key)
        if isinstance(dims, dict):
            try:
                if key == "mss_main":
                    return VesselSize(float(dims["Lpp"]), float(dims["B"]), float(dims["T"]))
                return VesselSize(float(dims["length"]), float(dims["beam"]), float(dims["draft"]))
            except (KeyError, TypeError, ValueError):
                continue
    raise ValueError(f"{where}: metadata must give the main dimensions as "
                     "'main_dimensions': {'length': m, 'beam': m, 'draft': m}")


@functools.lru_cache(maxsize=16)
def data_vessel(spec: str) -> Vessel:
    """The :class:`Vessel` of a data preset or a vessel file (cached: files are read once)."""
    spec = check_vessel(spec)
    if spec == "dd963":
        db = packaged("dd963_wigley")
        return Vessel.from_database(db, _size_from_metadata(db, "dd963"), name="dd963")
    if spec == "s175":
        with resources.as_file(resources.files("ship_env") / "data" / "s175.mat") as path:
            db = read_mss(path, name="s175")
        return Vessel.from_database(db, _size_from_metadata(db, "s175"), name="s175")
    if spec in PRESETS:
        raise ValueError(f"vessel = {spec!r} is a rational model family, not hydrodynamic data")
    db = read_vessel(spec)
    return Vessel.from_database(db, _size_from_metadata(db, spec), name=Path(spec).stem)


def vessel_model(spec: str, sea: SeaState, speed: float, heading: float) -> Any:
    """The vessel model (six motions, VesselModel's interface) of ``spec`` in ``sea``.

    Data vessels get the least-squares sea filter of order :data:`SEA_FILTER_ORDER`;
    ``dd963-papers`` its six-DOF model with the papers' sea filter; ``semisub`` the
    semi-submersible (speed must be 0).
    """
    spec = check_vessel(spec)
    if spec == "dd963-papers":
        return six_dof_model(sea, speed, heading)
    if spec == "semisub":
        return semisub_model(sea, heading, speed)
    return data_vessel_model(spec, sea, speed, heading)


def data_vessel_model(spec: str, sea: SeaState, speed: float, heading: float, *, sea_filter_model=None,
                      motions: Any = None) -> Any:
    """A data vessel's model in ``sea``: the least-squares sea filter of order
    :data:`SEA_FILTER_ORDER` (or ``sea_filter_model``) in front of the fitted ``motions``
    (default all five)."""
    if sea_filter_model is None:
        sea_filter_model = sea_filter(sea, speed, heading, order=SEA_FILTER_ORDER)
    return data_vessel(spec).model(sea, speed, heading, sea_filter=sea_filter_model, motions=motions)
