"""Ship particulars (SI) and the hydrostatic quantities estimated from them.

The papers give the DD-963 in feet; they are converted here, once, with
0.3048 m/ft (exact, international foot). Everything downstream is SI.

Hull-form estimates (waterplane area, its moments of inertia, KB) use standard
regressions from ship design, each cited where it is used. They were checked on
the S-175 container ship, whose ShipX data ship with this package: waterplane
coefficient 0.713 (ShipX C33 gives 0.709), longitudinal inertia -3.5 %,
transverse BM +0.8 %. docs/model.md lists every number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

FT = 0.3048  # m per international foot (exact)
LONG_TON = 1016.0469088  # kg per long ton (2240 lb), exact


@dataclass(frozen=True)
class ShipParticulars:
    """Main particulars of a monohull, SI.

    Attributes
    ----------
    name
        label.
    length
        length between perpendiculars L, m.
    beam
        moulded beam B, m.
    draft
        mean draft T, m.
    block_coefficient
        Cb = nabla / (L B T).
    gm
        transverse metacentric height GM, m.
    lcg
        longitudinal centre of gravity, m, positive FORWARD of midships.
    stated_displacement
        the displacement the source quotes, kg (documentation only:
        the model's mass is rho * nabla so that the ship floats at its stated draft).
    rho
        sea-water density, kg/m^3.
    g
        gravity, m/s^2.
    pitch_gyradius_ratio
        k55 / L.
    yaw_gyradius_ratio
        k66 / L.
    """

    name: str
    length: float
    beam: float
    draft: float
    block_coefficient: float
    gm: float
    lcg: float = 0.0
    stated_displacement: float | None = None
    rho: float = 1025.0
    g: float = 9.81
    pitch_gyradius_ratio: float = 0.25
    yaw_gyradius_ratio: float = 0.25

    def __post_init__(self) -> None:
        for attr in ("length", "beam", "draft", "gm", "rho", "g", "pitch_gyradius_ratio", "yaw_gyradius_ratio"):
            value = getattr(self, attr)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{attr} must be a positive finite number, got {value!r}")
        if not 0.3 <= self.block_coefficient <= 1.0:
            raise ValueError(f"block_coefficient must be in [0.3, 1.0], got {self.block_coefficient!r}")

    # ------------------------------------------------------------ volume, mass
    @property
    def volume(self) -> float:
        """Displaced volume nabla = Cb L B T, m^3."""
        return self.block_coefficient * self.length * self.beam * self.draft

    @property
    def mass(self) -> float:
        """Mass m = rho nabla, kg (Archimedes: the ship floats at the stated draft)."""
        return self.rho * self.volume

    # ------------------------------------------------------------- waterplane
    @property
    def waterplane_coefficient(self) -> float:
        """Cwp = (1 + 2 Cb) / 3 (Schneekluth & Bertram 1998, 'Ship Design for Efficiency
        and Economy', sec. 2.6; also Parsons 2003, SNAME 'Ship Design and Construction' ch. 11)."""
        return (1.0 + 2.0 * self.block_coefficient) / 3.0

    @property
    def waterplane_area(self) -> float:
        """A_wp = Cwp L B, m^2."""
        return self.waterplane_coefficient * self.length * self.beam

    @property
    def waterplane_inertia_longitudinal(self) -> float:
        """I_L = C_IL B L^3, m^4, C_IL = 0.350 Cwp^2 - 0.405 Cwp + 0.146 (D'Arcangelo,
        quoted by Parsons 2003, ch. 11), about the centre of flotation."""
        c = self.waterplane_coefficient
        return (0.350 * c * c - 0.405 * c + 0.146) * self.beam * self.length**3

    @property
    def waterplane_inertia_transverse(self) -> float:
        """I_T = C_I L B^3, m^4, C_I = 0.1216 Cwp - 0.0410 (D'Arcangelo, via Parsons 2003)."""
        return (0.1216 * self.waterplane_coefficient - 0.0410) * self.length * self.beam**3

    @property
    def kb(self) -> float:
        """Height of the centre of buoyancy above the keel, m: Morrish's formula
        KB = T (5/6 - Cb / (3 Cwp)) (Parsons 2003, ch. 11)."""
        return self.draft * (5.0 / 6.0 - self.block_coefficient / (3.0 * self.waterplane_coefficient))

    @property
    def bm_transverse(self) -> float:
        """BM_T = I_T / nabla, m."""
        return self.waterplane_inertia_transverse / self.volume

    @property
    def bm_longitudinal(self) -> float:
        """BM_L = I_L / nabla, m."""
        return self.waterplane_inertia_longitudinal / self.volume

    @property
    def kg(self) -> float:
        """KG = KB + BM_T - GM, m (GM is given; KB and BM_T estimated)."""
        return self.kb + self.bm_transverse - self.gm

    @property
    def gm_longitudinal(self) -> float:
        """GM_L = BM_L - (KG - KB) = BM_L - BM_T + GM, m."""
        return self.bm_longitudinal - (self.kg - self.kb)

    @property
    def vcg_above_waterline(self) -> float:
        """Height of G above the still waterline, KG - T, m (negative: G below it)."""
        return self.kg - self.draft

    # ------------------------------------------------------------------ roll
    @property
    def imo_roll_coefficient(self) -> float:
        """C = 0.373 + 0.023 B/T - 0.043 L/100 (IMO 2008 Intact Stability Code, Part A 2.3.4;
        L in metres), dimensionless."""
        return 0.373 + 0.023 * self.beam / self.draft - 0.043 * self.length / 100.0

    @property
    def roll_period(self) -> float:
        """Natural roll period T_r = 2 C B / sqrt(GM), s (IMO IS Code 2008, Part A 2.3.4;
        B and GM in metres). Empirical for the whole ship, so it includes added inertia."""
        return 2.0 * self.imo_roll_coefficient * self.beam / math.sqrt(self.gm)

    # ---------------------------------------------------------- gyradii
    @property
    def pitch_gyradius(self) -> float:
        """k55 = ratio * L, m."""
        return self.pitch_gyradius_ratio * self.length

    @property
    def yaw_gyradius(self) -> float:
        """k66 = ratio * L, m."""
        return self.yaw_gyradius_ratio * self.length


#: The papers' Spruance-class destroyer (OTC 4388 appendix; 1981 paper's application):
#: L 529 ft, B 55 ft, T 18 ft, Cb 0.461, GM 4.16 ft, LCG 1.07 ft aft, 6,800 t.
#: "6,800 ton" is read as long tons (US Navy practice): 6.909e6 kg, 1.4 % below
#: rho Cb L B T = 7.007e6 kg; the model uses rho Cb L B T (see docs/model.md).
DD963 = ShipParticulars(
    name="DD-963 Spruance-class destroyer",
    length=529.0 * FT,
    beam=55.0 * FT,
    draft=18.0 * FT,
    block_coefficient=0.461,
    gm=4.16 * FT,
    lcg=-1.07 * FT,
    stated_displacement=6800.0 * LONG_TON,
)

#: The DD-963's flight-deck (landing) spot, m from the CG (x forward, y to port): the one
#: definition behind ShipLanding-v0's ``spot`` and MotionConfig's default task point.
#: The ship is 161.2 m (529 ft) between perpendiculars with its CG 0.33 m (1.07 ft) aft
#: of midships, so the aft perpendicular lies 80.3 m aft of the CG. The flight deck is
#: aft, between the hangar (abaft the after stack) and the Sea Sparrow launcher and 5-in
#: mount on the stern; the spot is on the centreline 50 m aft of the CG (about 0.19 L
#: forward of the aft perpendicular). An estimate from the general arrangement, not
#: from a drawing.
FLIGHT_DECK_SPOT: tuple[float, float] = (-50.0, 0.0)
