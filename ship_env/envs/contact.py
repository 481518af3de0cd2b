"""The contact judge: where and how every touchdown, set-down and re-contact is judged.

A contact happens when the gap between the body (aircraft wheels, load underside) and
the deck point closes during a step (:func:`contact_hit`); linear interpolation places
it inside the step (:func:`contact_fraction`, :func:`lerp`), and the deck and body state
at that instant (:func:`contact_values`) are judged against the limits
(:class:`ContactLimits`) by :func:`judge_contact` (touchdown, set-down) or
:func:`judge_recontact` (a lifted load hit again by the deck). The answer, per env, is a
:class:`ContactVerdict`; its ``reason`` strings name the exceeded criteria
(:data:`CRITERIA`) or :data:`RE_CONTACT`.

Every function takes arrays over N environments and contains no Python loop over them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ship_env.checks import check_range

__all__ = [
    "CRITERIA",
    "RE_CONTACT",
    "ContactLimits",
    "ContactVerdict",
    "contact_crossing",
    "contact_fraction",
    "contact_hit",
    "contact_info",
    "contact_state",
    "contact_values",
    "judge_contact",
    "judge_recontact",
    "lerp",
]


@dataclass(frozen=True)
class ContactLimits:
    """Limits at contact: closing speed (m/s) and, where given, |roll| and |pitch| (rad).

    Attributes
    ----------
    max_relative_velocity
        Largest safe closing speed between deck and body, m/s.
    max_roll, max_pitch
        Largest safe |roll| and |pitch| of the deck, rad; None = not judged.
    """

    max_relative_velocity: float
    max_roll: float | None = None
    max_pitch: float | None = None

    @classmethod
    def from_user(cls, max_relative_velocity: float, max_roll_deg: float | None,
                  max_pitch_deg: float | None, prefix: str = "") -> "ContactLimits":
        """The limits from user keywords (angles in degrees at the edge), validated with their names.

        Parameters
        ----------
        max_relative_velocity
            Closing-speed limit, m/s, in (0, 50].
        max_roll_deg, max_pitch_deg
            Deck angle limits, deg, in (0, 90], or None (not judged).
        prefix
            Put in front of the keyword names in error messages.

        Returns
        -------
        ContactLimits
            The limits, angles in rad.

        Raises
        ------
        TypeError, ValueError
            If a limit is not a number or outside its range.
        """
        v = check_range(f"{prefix}max_relative_velocity", max_relative_velocity, 0.0, 50.0, low_open=True)
        angle = lambda n, a: None if a is None else math.radians(check_range(n, a, 0.0, 90.0, low_open=True))  # noqa: E731
        return cls(v, angle(f"{prefix}max_roll_deg", max_roll_deg), angle(f"{prefix}max_pitch_deg", max_pitch_deg))


#: The criteria a contact is judged on, in bit order (bit 0: relative velocity, bit 1:
#: roll, bit 2: pitch). A failure's reason joins the exceeded ones with "+".
CRITERIA = ("relative_velocity", "roll", "pitch")
#: The reason of a failed lift: the rising deck hit the load again before it cleared.
RE_CONTACT = "re_contact"
#: Failure-reason strings for each combination of exceeded criteria (bit mask -> string):
#: a lookup keeps the judge free of Python loops.
_REASONS = np.array(["+".join(c for b, c in enumerate(CRITERIA) if m >> b & 1) for m in range(8)], dtype=object)


@dataclass(frozen=True)
class ContactVerdict:
    """The judge's answer per env.

    Attributes
    ----------
    safe
        bool (N,): the contact was within every limit (True where nothing was judged).
    excess
        float (N,): how far the limits were exceeded, the sum over the criteria of
        max(0, value / limit - 1); it sets the penalty.
    reason
        (N,) strings: '' if safe, else the exceeded criteria (e.g.
        'relative_velocity+roll') or 're_contact'.
    """

    safe: np.ndarray
    excess: np.ndarray
    reason: np.ndarray


def judge_contact(relative_velocity: np.ndarray, roll: np.ndarray, pitch: np.ndarray,
                  limits: ContactLimits) -> ContactVerdict:
    """Judge contacts (touchdown, set-down) against the limits.

    Safe when every limited quantity is within its limit (limits are inclusive); the
    excess (how far the limits were exceeded, in multiples of each limit) sets the
    penalty.

    Parameters
    ----------
    relative_velocity
        Closing speed, m/s (+ = approaching; a separating contact is no impact).
    roll, pitch
        The deck's roll and pitch at contact, rad.
    limits
        The limits to judge against.

    Returns
    -------
    ContactVerdict
        Per element of the broadcast arrays.
    """
    rv = np.maximum(np.asarray(relative_velocity, dtype=float), 0.0)  # separating = no impact
    roll, pitch = np.abs(np.asarray(roll, dtype=float)), np.abs(np.asarray(pitch, dtype=float))
    zeros = np.zeros(np.broadcast(rv, roll, pitch).shape)
    ratios = [rv / limits.max_relative_velocity + zeros,
              zeros if limits.max_roll is None else roll / limits.max_roll + zeros,
              zeros if limits.max_pitch is None else pitch / limits.max_pitch + zeros]
    over = [r > 1.0 for r in ratios]
    excess = sum(np.maximum(r - 1.0, 0.0) for r in ratios)
    mask = over[0].astype(int) | over[1].astype(int) << 1 | over[2].astype(int) << 2
    return ContactVerdict(safe=mask == 0, excess=excess, reason=_REASONS[mask])


def judge_recontact(closing: np.ndarray, hit: np.ndarray, limits: ContactLimits) -> ContactVerdict:
    """Judge a lift: any re-contact fails it, its penalty growing with the impact speed.

    Parameters
    ----------
    closing
        (N,) closing speed at the judged instant, m/s (+ = approaching).
    hit
        (N,) bool: the deck hit the hoisted load again.
    limits
        The excess is the impact speed in multiples of ``limits.max_relative_velocity``.

    Returns
    -------
    ContactVerdict
        safe where there was no re-contact; reason 're_contact' where there was.
    """
    excess = np.where(hit, np.maximum(closing, 0.0) / limits.max_relative_velocity, 0.0)
    return ContactVerdict(safe=~hit, excess=excess, reason=np.where(hit, RE_CONTACT, ""))


def contact_hit(gap_prev: np.ndarray, gap_now: np.ndarray) -> np.ndarray:
    """Where the gap (body above deck, m) went from >= 0 to <= 0 during the step (not 0 to 0).

    Most steps have no env at or below the deck: one comparison and a count settle them
    (a step's cost matters most at N = 1, where every numpy call is ~0.3-1 us).

    Parameters
    ----------
    gap_prev, gap_now
        (N,) gap before and after the step, m.

    Returns
    -------
    numpy.ndarray
        (N,) bool.
    """
    below = gap_now <= 0.0
    if not np.count_nonzero(below):
        return below  # all False
    return below & (gap_prev >= 0.0) & ((gap_prev > 0.0) | (gap_now < 0.0))


def contact_fraction(gap_prev: np.ndarray, gap_now: np.ndarray, hit: np.ndarray) -> np.ndarray:
    """Fraction of the step at which the gap closed, by linear interpolation between the two samples.

    Parameters
    ----------
    gap_prev, gap_now
        (N,) gap before and after the step, m.
    hit
        (N,) bool: where a contact happened (:func:`contact_hit`).

    Returns
    -------
    numpy.ndarray
        (N,) in [0, 1]; 0 where not ``hit``.
    """
    denom = np.where(hit, gap_prev - gap_now, 1.0)
    return np.clip(np.where(hit, gap_prev / denom, 0.0), 0.0, 1.0)


def contact_crossing(gap_prev: np.ndarray, gap_now: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the gap closed during the step, and when.

    A contact happens when the gap (body above deck, m) goes from >= 0 to <= 0; linear
    interpolation between the two samples places it inside the step, so the judged
    velocities and angles do not depend on where the step boundaries fall.

    Parameters
    ----------
    gap_prev, gap_now
        As :func:`contact_hit` takes them.

    Returns
    -------
    hit : numpy.ndarray
        :func:`contact_hit`'s mask.
    fraction : numpy.ndarray
        :func:`contact_fraction`'s (N,) fraction of the step at contact.
    """
    hit = contact_hit(gap_prev, gap_now)
    return hit, contact_fraction(gap_prev, gap_now, hit)


def lerp(a: np.ndarray, b: np.ndarray, frac: np.ndarray) -> np.ndarray:
    """Linear interpolation a + frac (b - a); ``frac`` broadcasts over trailing axes."""
    frac = np.asarray(frac)
    if np.ndim(a) > frac.ndim:
        frac = frac.reshape(frac.shape + (1,) * (np.ndim(a) - frac.ndim))
    return a + frac * (b - a)


def contact_state(prev_true: np.ndarray, true_now: np.ndarray, prev_velocity: np.ndarray,
                  velocity: np.ndarray, frac: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The deck's state and the closing speed at the interpolated contact instant.

    Parameters
    ----------
    prev_true, true_now
        (N, 4) true deck-point quantities (z, vz, roll, pitch) before and after the step.
    prev_velocity, velocity
        (N,) body vertical velocity before and after the step, m/s, + up.
    frac
        (N,) fraction of the step at contact.

    Returns
    -------
    closing : numpy.ndarray
        (N,) closing speed, m/s: the deck rising into the body, or the body falling onto it.
    deck : numpy.ndarray
        (N, 4) z, vz, roll, pitch of the deck at contact.
    """
    deck = lerp(prev_true, true_now, frac)
    body_v = lerp(prev_velocity, velocity, frac)
    return deck[:, 1] - body_v, deck


def contact_info(closing: np.ndarray, deck: np.ndarray, ended: np.ndarray) -> dict[str, np.ndarray]:
    """The judged instant's info arrays, NaN where the episode did not end.

    Parameters
    ----------
    closing
        (N,) closing speed, m/s.
    deck
        (N, 4) deck state (z, vz, roll, pitch) at the judged instant.
    ended
        (N,) bool: where the values count.

    Returns
    -------
    dict
        relative_velocity (m/s), deck_velocity (m/s), deck_roll_deg, deck_pitch_deg.
    """
    nan = np.nan
    return {
        "relative_velocity": np.where(ended, closing, nan),
        "deck_velocity": np.where(ended, deck[:, 1], nan),
        "deck_roll_deg": np.where(ended, np.degrees(deck[:, 2]), nan),
        "deck_pitch_deg": np.where(ended, np.degrees(deck[:, 3]), nan),
    }


def contact_values(prev_true: np.ndarray, true_now: np.ndarray, prev_velocity: np.ndarray,
                   velocity: np.ndarray, frac: np.ndarray, ended: np.ndarray
                   ) -> tuple[np.ndarray, dict[str, np.ndarray], np.ndarray]:
    """Deck and body state at the interpolated contact instant, and its info arrays.

    :func:`contact_state` followed by :func:`contact_info`.

    Parameters
    ----------
    prev_true, true_now, prev_velocity, velocity, frac
        As :func:`contact_state` takes them.
    ended
        (N,) bool: where the info values count (NaN elsewhere).

    Returns
    -------
    closing : numpy.ndarray
        (N,) relative closing velocity, m/s.
    info : dict
        :func:`contact_info`'s arrays.
    deck : numpy.ndarray
        (N, 4) deck state at contact.
    """
    closing, deck = contact_state(prev_true, true_now, prev_velocity, velocity, frac)
    return closing, contact_info(closing, deck, ended), deck
