"""`SeaState`: a unidirectional random sea (wind sea, optionally plus swell) and sea-state presets.

Sea-state codes 0-9 follow the open-ocean North Atlantic table of Bales (1983),
"Designing ships to the natural environment", Naval Engineers Journal 95(2), as
reproduced in Lewis (ed.), *Principles of Naval Architecture* Vol. III (SNAME 1989,
ch. 8) and in Fossen's *Handbook of Marine Craft Hydrodynamics*: mean significant
wave height of each code's range and the most probable modal period. Table values::

    code  Hs range (m)  Hs mean (m)  most probable Tp (s)
    0-1   0 - 0.1       0.05         (not given)
    2     0.1 - 0.5     0.3          7.5
    3     0.5 - 1.25    0.88         7.5
    4     1.25 - 2.5    1.88         8.8
    5     2.5 - 4       3.25         9.7
    6     4 - 6         5.0          12.4
    7     6 - 9         7.5          15.0
    8     9 - 14        11.5         16.4
    9     > 14          (none)       20.0

Deviations, on purpose:

* code 5 uses the papers' sea instead (Triantafyllou & Bodson 1982; Triantafyllou &
  Athans 1981: "sea state 5, fully developed, H = 10 ft, wm = 0.72 rad/s"), i.e.
  Hs = 3.048 m and Tp = 2 pi / 0.72 = 8.727 s. Both lie inside the table's code-5
  ranges (Hs 2.5-4 m, Tp 8.3-15.5 s); the project reproduces the papers.
* code 9 has no mean height in the table (">14 m"): we use 16 m.
* codes 0-1 have no period in the table: we use the lower bound 2 s (ripples are short).
* code 0 is calm, Hs = 0. The preset exists and its spectrum is identically zero,
  but a calm sea has no shaping filter: :func:`ship_env.sea.papers_sea_filter` and
  :func:`ship_env.sea.fit_sea_filter` refuse it with a ValueError. Use code >= 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ship_env.checks import check_range
from ship_env.sea.spectra import check_shape, single_peak

HS_RANGE = (0.0, 20.0)  # m; 0 allowed only for the calm preset (see module docstring)
PEAK_PERIOD_RANGE = (2.0, 25.0)  # s
GAMMA_RANGE = (1.0, 10.0)

#: code -> (hs m, peak_period s, note); see the module docstring for the source.
SEA_STATE_TABLE: dict[int, tuple[float, float, str]] = {
    0: (0.0, 2.0, "calm (glassy); no period in the table, 2 s placeholder"),
    1: (0.05, 2.0, "calm (rippled); no period in the table, 2 s used"),
    2: (0.3, 7.5, "smooth (wavelets), Bales 1983"),
    3: (0.88, 7.5, "slight, Bales 1983"),
    4: (1.88, 8.8, "moderate, Bales 1983"),
    5: (3.048, 2.0 * math.pi / 0.72, "rough; papers' sea (Hs 10 ft, wm 0.72 rad/s), table: 3.25 m, 9.7 s"),
    6: (5.0, 12.4, "very rough, Bales 1983"),
    7: (7.5, 15.0, "high, Bales 1983"),
    8: (11.5, 16.4, "very high, Bales 1983"),
    9: (16.0, 20.0, "phenomenal; table gives '>14 m', 16 m chosen"),
}

#: The sea states with waves, 1..9: what the motion models, the envs and the command
#: line accept (the calm 0 has no spectrum to shape: see the module docstring).
SEA_STATES: tuple[int, ...] = tuple(code for code, (hs, _, _) in SEA_STATE_TABLE.items() if hs > 0)


@dataclass(frozen=True)
class SeaState:
    """A unidirectional sea: a wind sea and an optional swell, each Bretschneider or JONSWAP.

    Attributes
    ----------
    hs
        significant wave height of the wind sea, m, in [0, 20] (0 = calm).
    peak_period
        its peak (modal) period, s, in [2, 25].
    shape
        "bretschneider" (papers) or "jonswap".
    gamma
        JONSWAP peak enhancement in [1, 10] (ignored for Bretschneider).
    swell_hs, swell_peak_period
        the swell component, m and s (both or neither).
    swell_shape, swell_gamma
        its spectrum shape and peak enhancement.
    """

    hs: float
    peak_period: float
    shape: str = "bretschneider"
    gamma: float = 3.3
    swell_hs: float | None = None
    swell_peak_period: float | None = None
    swell_shape: str = "jonswap"
    swell_gamma: float = 3.3

    def __post_init__(self) -> None:
        set_ = object.__setattr__  # frozen: normalise the fields once, here
        set_(self, "hs", check_range("hs", self.hs, *HS_RANGE))
        set_(self, "peak_period", check_range("peak_period", self.peak_period, *PEAK_PERIOD_RANGE))
        set_(self, "shape", check_shape("shape", self.shape))
        set_(self, "gamma", check_range("gamma", self.gamma, *GAMMA_RANGE))
        set_(self, "swell_shape", check_shape("swell_shape", self.swell_shape))
        set_(self, "swell_gamma", check_range("swell_gamma", self.swell_gamma, *GAMMA_RANGE))
        if (self.swell_hs is None) != (self.swell_peak_period is None):
            raise ValueError(
                "swell_hs and swell_peak_period go together: give both or neither "
                f"(got swell_hs={self.swell_hs!r}, swell_peak_period={self.swell_peak_period!r})"
            )
        if self.swell_hs is not None:
            # A swell of zero height would be a silent no-op component: refuse it.
            set_(self, "swell_hs", check_range("swell_hs", self.swell_hs, 0.0, HS_RANGE[1], low_open=True))
            set_(self, "swell_peak_period",
                 check_range("swell_peak_period", self.swell_peak_period, *PEAK_PERIOD_RANGE))

    # ---------------------------------------------------------------- presets
    @classmethod
    def from_code(cls, code: int, shape: str = "bretschneider", gamma: float = 3.3) -> "SeaState":
        """Preset for sea state ``code``, 0-9 (see the module docstring for the table and its source).

        0 is the calm preset (no waves); the models need a sea state of :data:`SEA_STATES`
        (1..9). A bad ``code`` raises ValueError naming it ``sea_state``, the name users
        give it (the env's keyword, the command line's --sea-state).
        """
        if isinstance(code, bool) or not isinstance(code, (int, np.integer)) or int(code) not in SEA_STATE_TABLE:
            low, high = min(SEA_STATES), max(SEA_STATES)
            raise ValueError(f"sea_state = {code!r} is not a sea state; valid sea states: integers {low}..{high} "
                             f"(and 0 for a calm sea, which has no waves to model)")
        hs, peak_period, _ = SEA_STATE_TABLE[int(code)]
        return cls(hs=hs, peak_period=peak_period, shape=shape, gamma=gamma)

    @classmethod
    def papers(cls) -> "SeaState":
        """The papers' sea: Bretschneider, Hs = 10 ft = 3.048 m, wm = 0.72 rad/s (code 5)."""
        return cls.from_code(5)

    # ------------------------------------------------------------- properties
    @property
    def has_swell(self) -> bool:
        return self.swell_hs is not None

    @property
    def is_calm(self) -> bool:
        """True when there is no wave energy at all (hs = 0 and no swell)."""
        return self.m0 == 0.0

    @property
    def modal_frequency(self) -> float:
        """Wind-sea modal (peak) frequency 2 pi / peak_period, rad/s."""
        return 2.0 * math.pi / self.peak_period

    @property
    def swell_modal_frequency(self) -> float | None:
        """Swell modal frequency, rad/s (None without swell)."""
        return None if self.swell_peak_period is None else 2.0 * math.pi / self.swell_peak_period

    @property
    def modal_frequencies(self) -> tuple[float, ...]:
        """Modal frequencies of all components (wind sea first), rad/s."""
        swell = self.swell_modal_frequency
        return (self.modal_frequency,) if swell is None else (self.modal_frequency, swell)

    @property
    def m0(self) -> float:
        """Total variance of the wave elevation, m^2 (exact: every shape is normalised)."""
        return (self.hs**2 + (self.swell_hs or 0.0) ** 2) / 16.0

    @property
    def total_hs(self) -> float:
        """Significant wave height of the whole sea, 4 sqrt(m0), m."""
        return 4.0 * math.sqrt(self.m0)

    def components(self) -> tuple["SeaState", ...]:
        """The sea split into single-peak seas (wind sea first, then swell if any)."""
        wind = SeaState(self.hs, self.peak_period, self.shape, self.gamma)
        if not self.has_swell:
            return (wind,)
        swell = SeaState(self.swell_hs, self.swell_peak_period, self.swell_shape, self.swell_gamma)
        return (wind, swell)

    def spectrum(self, omega: np.ndarray | float) -> np.ndarray:
        """One-sided spectrum S(omega), m^2 s/rad, same shape as ``omega`` (rad/s)."""
        out = single_peak(omega, self.hs, self.peak_period, self.shape, self.gamma)
        if self.has_swell:
            out = out + single_peak(omega, self.swell_hs, self.swell_peak_period,
                                    self.swell_shape, self.swell_gamma)
        return out
