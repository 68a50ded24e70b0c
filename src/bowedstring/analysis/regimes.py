"""Regimes of the bowed string (the colours of Euphonics 9.7 B) and the criteria that decide them.

In order (docs/analysis.md gives the reasoning and the cases the thresholds were set on):

1. ``decaying`` (yellow): the motion is not sustained, read from the string's motion: no main
   slip starts in the window (continuous slipping, or no motion); or the run covers the
   fundamental's decay time tau1 = Q1 / (pi f0) and the amplitude falls over the final tau1 by
   more than ``max_decay_ratio`` of what the free string's does (the bow makes up too little
   of the string's loss); or the motion is periodic and its amplitude, relative to the bow
   speed, falls within the window faster than ``max_decay_db_per_period`` (a fast collapse);
   or the motion has one main slip per period (or fewer) and the bow holds the string (some
   contact point moves within ``held_tolerance`` of the bow speed of the bow, whatever its
   friction state) for less than ``min_stick_ratio`` of the Helmholtz sticking time 1 - beta
   (no sticking phase, no sharp corners). A periodic motion with two or more main slips per
   period is labelled by its slips however briefly it is held: steady double slipping below
   the minimum force is held for only 0.3-0.8 of 1 - beta;
2. ``raucous`` (black): the bridge force is not periodic at about 1/f0 (autocorrelation below
   ``min_periodicity``);
3. ``helmholtz`` (red): one main slip per period and a sawtooth bridge force (similarity at
   least ``min_sawtooth``) whose range is Helmholtz's within ``flyback_tolerance``: between
   the flyback 2 Z0 v_b / beta (Euphonics 9.2) less what a corner rounded over w periods can
   take off a sawtooth, (1 - w), and the flyback itself (a rounding never adds range),
   w = (slip time - beta T) / T (a rounded corner starts the slip early and ends it late), with
   beta of the bow's far edge for the lower limit and of its near edge for the upper; and main
   slips lasting at least ``min_slip_time`` beta periods of the near edge (the corner's trip
   from the bow to the bridge and back; rounding only lengthens it). The slip time is the
   string's: the time in a main slip in which the bow holds no point. Partial slips do not
   count. A one-slip motion with a short slip and a large flyback (a faster slip) is a higher
   type;
4. ``double_slip`` (orange): two main slips per period, at least ``min_double_slip_spacing``
   periods apart (the extra slip falls inside the sticking phase; two slips close together are
   a Helmholtz slip split in two, a higher type);
5. ``higher_type`` (white): any other periodic motion (Raman's higher types, S-motion: one slip
   per period without the sawtooth, or three and more; or a slip count per period more than
   SLIP_COUNT_TOLERANCE from a whole number, a window in which the motion changes).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import cache

from ..errors import ParameterError, check_range

REGIMES = ("helmholtz", "double_slip", "decaying", "raucous", "higher_type")
SLIP_COUNT_TOLERANCE = 0.25     # slips per period this far from a whole number: a window mixing two motions


@dataclass(frozen=True)
class Criteria:
    """Thresholds of the analysis, each with its default (docs/analysis.md)."""

    periods: int = 10                       # final periods analysed (measured ones when periodic)
    period_tolerance: float = 0.06          # a flyback pitch, and a transient's intervals, agree with the period within this
    lag_search: float = 0.12                # periodicity: lags within +-12 % (about 200 cents) of 1/f0
    min_periodicity: float = 0.9            # autocorrelation of the low-passed bridge force
    min_sawtooth: float = 0.8               # sawtooth similarity for Helmholtz motion
    flyback_tolerance: float = 0.25         # Helmholtz: folded bridge-force range within this of 2 Z0 v_b / beta
    min_slip_time: float = 0.9              # Helmholtz: main-slip time per period at least this x beta periods
    min_slip_share: float = 0.1             # share of the bow's travel per period a main slip takes up
    min_double_slip_spacing: float = 0.3    # shorter interval between the two slips of double slipping [periods]
    min_stick: float = 0.02                 # sticks shorter than this (in periods) inside a slip are bridged
    partial_resolution: float = 0.0         # partial slips, and sticks between them, shorter than this (in periods) are not counted
    min_stick_ratio: float = 0.5            # held time (some point moves with the bow) / (1 - beta) below which a one-slip motion is not held
    held_tolerance: float = 0.05            # a point moves with the bow within this fraction of the bow speed
    max_decay_ratio: float = 0.5            # amplitude fall over tau1, as a fraction of the free fundamental's, that counts as decaying
    max_decay_db_per_period: float = 0.2    # amplitude fall of a periodic motion in the window that counts as decaying
    max_transient_periods: int = 25         # longer transients count as not established (Guettler)

    def __post_init__(self):
        for name in ("periods", "max_transient_periods"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 3:
                raise ParameterError(name, value, "must be a whole number >= 3")
        check_range("period_tolerance", self.period_tolerance, 0.0, 0.25, lo_open=True)
        check_range("lag_search", self.lag_search, 0.0, 0.25, lo_open=True)
        for name in ("min_periodicity", "min_sawtooth", "min_slip_share", "min_stick_ratio",
                     "min_double_slip_spacing", "held_tolerance", "max_decay_ratio", "flyback_tolerance",
                     "min_slip_time"):
            check_range(name, getattr(self, name), 0.0, 1.0)
        check_range("min_stick", self.min_stick, 0.0, 0.5)
        check_range("partial_resolution", self.partial_resolution, 0.0, 0.1)
        check_range("max_decay_db_per_period", self.max_decay_db_per_period, 0.0, None, lo_open=True)

    @classmethod
    def with_options(cls, **options) -> Criteria:
        """The defaults with ``options`` replaced; an unknown name is an error that lists the known ones.
        With no options, the one default Criteria (frozen, so it is shared: checking its fields
        anew took 17 us of every cell's analysis)."""
        if not options:
            return _defaults(cls)
        known = [f.name for f in fields(cls)]
        for name in options:
            if name not in known:
                raise ParameterError("analysis option", name, "known: " + ", ".join(known))
        return cls(**options)

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@cache
def _defaults(cls) -> Criteria:
    """``cls()``, made once."""
    return cls()


def classify(c: Criteria, *, held_ratio: float, main_slips: int, periodicity: float, trend_db: float,
             decay_ratio: float | None, slips_per_period: float, slip_spacing: float | None,
             sawtooth: float, flyback: tuple | None = None, slip_time: float | None = None,
             beta: float | None = None) -> str:
    """The regime (one of REGIMES) for the measured figures of the window, by criteria ``c``.
    ``decay_ratio``: the amplitude's fall over the final decay time of the fundamental as a
    fraction of the free fundamental's fall (None when the run is shorter than that time);
    ``flyback``: (the bridge force's folded range / 2 Z0 v_b / beta of the bow's far edge, the
    same of its near edge), None when the bow is still; ``slip_time``: main-slip time (in which
    the bow holds no point) per period / ``beta`` (None: not known); ``beta``: the bow's near
    edge's (the bow centre's for a point bow), whose slip is the whole contact's. A figure that
    is None does not decide."""
    periodic = periodicity >= c.min_periodicity
    slips = round(slips_per_period)
    if main_slips == 0 or (periodic and trend_db < -c.max_decay_db_per_period):
        return "decaying"
    if decay_ratio is not None and decay_ratio > c.max_decay_ratio:     # the bow does not sustain the motion
        return "decaying"
    if slips <= 1 and held_ratio < c.min_stick_ratio:      # a one-slip motion the bow no longer holds: no corners
        return "decaying"
    if not periodic:
        return "raucous"
    if abs(slips_per_period - slips) > SLIP_COUNT_TOLERANCE:
        return "higher_type"
    if slips == 1 and sawtooth >= c.min_sawtooth and _helmholtz_corner(c, flyback, slip_time, beta):
        return "helmholtz"
    if slips == 2 and slip_spacing is not None and slip_spacing >= c.min_double_slip_spacing:
        return "double_slip"
    return "higher_type"


def _helmholtz_corner(c: Criteria, flyback: tuple | None, slip_time: float | None, beta: float | None) -> bool:
    """Whether the one slip per period is Helmholtz's: a slip of at least ``min_slip_time`` beta
    periods and a range of the bridge force (``flyback``, in units of 2 Z0 v_b / beta of the far
    and the near edge) within ``flyback_tolerance`` of the interval a sawtooth of range 1 takes
    when its corner is rounded over w = (slip_time - 1) beta periods: smoothing by any
    non-negative kernel w periods wide leaves a range between 1 - w (a uniform kernel, the widest
    rounding) and 1 (docs/analysis.md, "Flyback")."""
    if slip_time is not None and slip_time < c.min_slip_time:
        return False
    if flyback is None:
        return True
    rounded = 1.0 - max(0.0, slip_time - 1.0) * beta if slip_time is not None and beta is not None else 1.0
    return flyback[0] >= (1 - c.flyback_tolerance) * rounded and flyback[1] <= 1 + c.flyback_tolerance
