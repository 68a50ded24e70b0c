"""Turn the model objects into a Plan: the time step, the contact points, the sampled bow motion
and the reflection kernels, which every engine runs (engines/; the numba engine lays them out
for its kernel in engines/numba/inputs.py).

Time step (Euphonics 9.7.1): for N >= 2 contact points dt = dx / (k c), dx the point spacing and
k = 1..MAX_STEPS_PER_GAP steps per gap (sample_rate = k c / dx; k = 1 by default), so a
transverse wave crosses a gap in k steps, through a two-tap filter with the string's loss over
the gap (_gap_kernel); the point bow runs at a settable rate, by default the rate of 6 points
over 10 mm (DEFAULT_SPACING), so that point and finite-width results compare like for like.
Wave families: transverse (impedance Z0) and, when the string has torsion, torsional (impedance
Z_t, speed c_t). Torsional waves cross the whole bow in about a step, so the string under the bow
turns as one within a step: the torsional waves meet the bow at one node at its centre, shared by
all the points (engines/numba/kernel.solve_contacts), with no torsional gaps; the bridge side runs to the node
(at least reflection.minimum_delay(1) steps) and the finger side is the rest of the torsional loop,
so that the torsional partials keep their frequencies. The loss of the loop is shared: the bridge
side and the gaps carry the string's loss over their lengths, the finger side the rest
(docs/model.md).

A moving bow (beta changing with the gesture; docs/model.md, "A moving bow"): the bridge-side and
finger-side kernels are designed for the gesture's extreme positions, and two variable
fractional delays (engines/numba/kernel._read_between) take up the difference: on the way to the
bridge the extra bridge-side round trip E = 2 (x - x_min) / (c dt), on the way to the finger the
complement E_max - E, so that the loop's length, and with it the pitch, never changes. A wave
that leaves the point at t_e and meets it again at t_a has travelled (x(t_e) + x(t_a)) / c on
the bridge side, so each read takes the mean of E at those two times (Travel.extras: the
gesture is known ahead); the bridge force is the wave that left the point at t_e with
t_e + x(t_e) / c = t. Each read adds one step (READ_STEP) so that it is causal; a stiff
string's finger side takes their low pass off the string's loss. A still bow has none of this
(Plan.travel None): the same kernels, buffers and arithmetic as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from . import reflection
from .bow import Bow
from .errors import ParameterError, check_range
from .friction import FrictionModel
from .limits import MAX_DURATION, MAX_SAMPLE_RATE, MIN_SAMPLE_RATE, RECORD, STARTS
from .motion import Gesture
from .starts import travel_past
from .strings import String

DEFAULT_SPACING = 0.010 / 5      # m: the 6-hair, 10 mm cello bow of Euphonics 9.7
MAX_STEPS_PER_GAP = 8            # sample_rate = k c / spacing for hairs > 1, k = 1..8
MIN_STEPS = 16                   # time steps of the shortest run
CONTACT_ROWS = 9                 # rows of Buffers.contacts (engines/numba/kernel.py: C_U ... C_NORMAL)
READ_STEP = 1.0                  # steps of fixed delay in each variable read of a moving bow (causality)
TRAVEL_READS = 2                 # variable reads in a moving bow's loop: to the bridge, to the finger
MAX_READ_RATE = 0.5              # samples per step that a moving bow's read delays may change by at most


@dataclass(frozen=True)
class Travel:
    """A moving bow's variable delays (module docstring). The extra transverse bridge-side round
    trip with the bow at beta is E = (beta - beta_lo) samples_per_beta [samples], 0..span[0];
    per step the reads take it at the times of Travel.extras, family f's bridge side
    E_b inv_ratio[f], its finger side span[f] - E_f inv_ratio[f] (the torsional waves with the
    transverse timing: their delays are shorter, a small error); the bridge force is read at
    force_delay + E_force / 2."""

    beta_lo: float                 # the gesture's smallest beta
    samples_per_beta: float        # 2 L / (c dt): transverse round-trip samples per unit beta
    force_delay: float             # transverse bridge-side one-way delay at beta_lo [samples]
    bridge_lead: float             # the bridge kernel's delay: from the bridge read to the point [samples]
    finger_lead: float             # the finger kernel's: from the finger read to the last point [samples]
    inv_ratio: np.ndarray          # (F,) c / c_family: 1 transverse, 1 / speed_ratio torsional
    span: np.ndarray               # (F,) E at the gesture's largest beta per family [samples]

    def extra(self, beta: np.ndarray) -> np.ndarray:
        """E [samples] with the bow at ``beta`` (clipped to 0..span[0] against rounding)."""
        return np.clip((beta - self.beta_lo) * self.samples_per_beta, 0.0, self.span[0])

    def extras(self, gesture: Gesture, steps: np.ndarray, dt: float) -> np.ndarray:
        """(3, n): at each of ``steps`` the E of the read to the bridge, of the read to the
        finger and of the bridge force [samples] (module docstring): a read's output meets the
        point ``lead`` steps later and left it READ_STEP + its delay earlier, and the bridge
        force at step n is the wave that left the point at n - force_delay - E / 2 (first
        order in the bow's speed along the string; the bow held at beta(0) before t = 0)."""
        def at(n):
            return self.extra(gesture.beta.sample(np.maximum(n, 0.0) * dt))

        now = at(steps.astype(float))
        return np.stack([0.5 * (at(steps + self.bridge_lead) + at(steps - READ_STEP - now)),
                         0.5 * (at(steps + self.finger_lead) + at(steps - READ_STEP - (self.span[0] - now))),
                         at(steps - self.force_delay - 0.5 * now)])

    def read_delays(self, extras: np.ndarray) -> list[tuple]:
        """Per family, (delay of the read to the bridge, of the read to the finger) [samples]
        at ``extras`` (a column of Travel.extras, or all of them: arrays; the numba kernel
        computes the same)."""
        return [(READ_STEP + extras[0] * r, READ_STEP + np.maximum(s - extras[1] * r, 0.0))
                for r, s in zip(self.inv_ratio, self.span)]

    def bridge_force_delay(self, extras: np.ndarray) -> float:
        """The one-way transverse delay of the bridge force's read [samples] at one step's
        ``extras`` (the numba kernel computes the same)."""
        return self.force_delay + 0.5 * extras[2]

    def reach(self, family: int) -> tuple[int, int]:
        """Steps back that the reads reach into (bridge-side rings, finger-side rings) of ``family``."""
        span = self.span[family]
        return (int(max(READ_STEP + span, self.force_delay + 0.5 * span)) + 3, int(READ_STEP + span) + 3)


@dataclass(frozen=True)
class Plan:
    """Everything one run needs, in the scheme's terms. Times in s, rates in Hz."""

    string: String
    bow: Bow
    motion: Gesture
    friction: FrictionModel
    start: str
    duration: float
    sample_rate: float
    positions: np.ndarray          # contact points from the bridge [m]
    v_bow: np.ndarray              # bow speed per step [m/s]
    f_bow: np.ndarray              # bow force per step [N]
    impedances: tuple              # per wave family [kg/s]
    bridge: tuple                  # reflection.Kernel per family, bridge side
    finger: tuple                  # reflection.Kernel per family, finger side (whole-loop filter)
    gaps: tuple                    # reflection.Kernel of the transverse gap between neighbouring points (1,)
    force: reflection.Kernel       # bow -> bridge delay for the bridge force
    every: int                     # per-point outputs every this many steps (0: none)
    beta_bow: np.ndarray = field(default_factory=lambda: np.zeros(0))   # bow-centre beta per step (empty: still, bow.beta)
    tilt_bow: np.ndarray = field(default_factory=lambda: np.zeros(0))   # tilt weight slope per step (empty: bow.weights)
    travel: Travel | None = None         # a moving bow's variable delays (None: a still bow)
    travel_extras: np.ndarray = field(default_factory=lambda: np.zeros((3, 0)))   # (3, n_steps) Travel.extras

    @property
    def dt(self) -> float:
        return 1.0 / self.sample_rate

    @property
    def n_steps(self) -> int:
        return self.v_bow.size

    @property
    def families(self) -> tuple:
        return ("transverse", "torsional")[: len(self.impedances)]

    def steps(self, first: int, last: int) -> "Plan":
        """This plan over steps [first, last) of the run: the gesture sampled there (stream.py)."""
        steps = np.arange(first, last)
        c = self.motion.sample(steps * self.dt)
        extras = self.travel.extras(self.motion, steps, self.dt) if self.travel else np.zeros((3, 0))
        return replace(self, v_bow=c.speed, f_bow=c.force, beta_bow=c.beta, tilt_bow=c.tilt, travel_extras=extras)

    def controls(self) -> dict:
        """The per-step controls, by field name (to carry a block's into another plan)."""
        return {"v_bow": self.v_bow, "f_bow": self.f_bow, "beta_bow": self.beta_bow, "tilt_bow": self.tilt_bow,
                "travel_extras": self.travel_extras}

    def buffers(self) -> "Buffers":
        """Fresh wave buffers filled by the start condition."""
        b = Buffers.empty(self)
        STARTS[self.start](self, b)
        if self.travel is not None:
            travel_past(self, b)
        return b

    def describe(self) -> dict:
        """Every parameter, flat, for run metadata."""
        return (self.string.describe() | self.bow.describe() | self.motion.describe()
                | self.friction.describe()
                | {"start": self.start, "duration_s": self.duration, "sample_rate_hz": self.sample_rate,
                   "record_every": self.every})


def _ring_size(kernels, reach: int = 0) -> int:
    """A power of two above every lag that ``kernels`` read, and above ``reach`` (>= 2)."""
    need = max(max(k.lag + k.taps.size for k in kernels), reach)
    return 1 << max(1, math.ceil(math.log2(need)))


class Buffers(NamedTuple):
    """The waves' state, which the start conditions fill: doubled ring buffers of the waves that
    left the end points, ring buffers of the waves that left every point (for the gaps), scratch
    for the waves arriving at each point, and each point's stick/slip state. A NamedTuple, so that
    an engine can hand it to compiled code as it is; a friction law's own state is the engine's."""

    hist_b: np.ndarray
    hist_f: np.ndarray
    to_finger: np.ndarray          # (F, N, G): wave leaving point i towards the finger at step n, slot n mod G
    to_bridge: np.ndarray          # (F, N, G): the same towards the bridge
    from_left: np.ndarray          # (F, N) scratch: waves arriving this step from the bridge side
    from_right: np.ndarray         # (F, N) scratch: from the finger side
    state: np.ndarray              # (N,) int8: 0 stick, 1 slip, -1 reverse slip
    contacts: np.ndarray           # (CONTACT_ROWS, N) scratch and last total forces of a coupled solve (kernel.solve_contacts)
    # A moving bow's delay lines (Travel), doubled rings as hist_b / hist_f ((F, 0): a still bow):
    at_bridge: np.ndarray          # the wave to the bridge after its variable read (the bridge kernel's input)
    at_finger: np.ndarray          # the wave to the finger after its variable read (the finger kernel's input)

    @classmethod
    def empty(cls, plan: Plan) -> "Buffers":
        n_fam, n_pts = len(plan.impedances), plan.bow.hairs
        gap_ring = _ring_size(plan.gaps)
        travel = plan.travel
        reach = [travel.reach(f) if travel else (0, 0) for f in range(n_fam)]
        size_b = 2 * _ring_size(plan.bridge + (plan.force,), max(r[0] for r in reach))
        size_f = 2 * _ring_size(plan.finger, max(r[1] for r in reach))
        moving_b, moving_f = (size_b, size_f) if travel else (0, 0)
        return cls(hist_b=np.zeros((n_fam, size_b)), hist_f=np.zeros((n_fam, size_f)),
                   to_finger=np.zeros((n_fam, n_pts, gap_ring)), to_bridge=np.zeros((n_fam, n_pts, gap_ring)),
                   from_left=np.zeros((n_fam, n_pts)), from_right=np.zeros((n_fam, n_pts)),
                   state=np.zeros(n_pts, dtype=np.int8), contacts=np.zeros((CONTACT_ROWS, n_pts)),
                   at_bridge=np.zeros((n_fam, moving_b)), at_finger=np.zeros((n_fam, moving_f)))

    @staticmethod
    def past(hist: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(step numbers n = -1, -2, ... that ``hist`` can hold, their times [s])."""
        n = -np.arange(1, hist.size // 2)
        return n, n * dt

    @staticmethod
    def write_past(hist: np.ndarray, n: np.ndarray, values: np.ndarray) -> None:
        """Store ``values`` as the waves of steps ``n`` (< 0) in a doubled ring buffer."""
        size = hist.size // 2
        pos = np.mod(n, size)
        hist[pos] = values
        hist[pos + size] = values


def _loop_loss(string: String, omega: np.ndarray) -> np.ndarray:
    """Loss -ln|G| of the whole loop, 2 alpha(w) L, made smooth at w = 0.

    Only its values at the partials matter. Below the first partial w1 it is replaced by the
    even quartic with the same value, slope and curvature at w1: the damping law's eta_F term is
    proportional to |w|, and that kink at w = 0 would give the kernel a long two-sided tail."""
    w1 = 2 * np.pi * float(string.partial_frequencies(1))
    h = 1e-3 * w1
    loss = lambda w: 2 * string.length * string.transverse_propagation(w)[1]  # noqa: E731
    value = loss(w1)
    slope = (loss(w1 + h) - loss(w1 - h)) / (2 * h)
    curve = (loss(w1 + h) - 2 * value + loss(w1 - h)) / h**2
    # A + B w^2 + C w^4 with matching value, slope and curvature at w1
    c4 = (curve - slope / w1) / (8 * w1**2)
    b2 = (slope - 4 * c4 * w1**3) / (2 * w1)
    a0 = value - b2 * w1**2 - c4 * w1**4
    return np.where(omega >= w1, loss(np.maximum(omega, w1)), a0 + b2 * omega**2 + c4 * omega**4)


def _finger_kernel(string: String, dt: float, tau: float, bridge: reflection.Kernel, tau_b: float,
                   gap: reflection.Kernel, crossings: int, reads: int = 0) -> reflection.Kernel:
    """The transverse finger side (cached on the kernels' lags and taps; see _designed_finger)."""
    return _designed_finger(string, dt, tau, (bridge.lag, tuple(bridge.taps)), tau_b, (gap.lag, tuple(gap.taps)),
                            crossings, reads)


@lru_cache(maxsize=32)
def _designed_finger(string: String, dt: float, tau: float, bridge: tuple, tau_b: float, gap: tuple,
                     crossings: int, reads: int = 0) -> reflection.Kernel:
    """The finger-side kernel: delay ``tau`` [samples], sign -1, the dispersion of the whole loop,
    G(w) = exp(-i (2 k(w) L - w 2L/c) - loss(w)), and the part of its loss that the bridge kernel
    (delay ``tau_b``), the ``crossings`` gap kernels (lag, taps) and a moving bow's ``reads``
    variable delays (each a delay_kernel: Travel) do not supply. A stiff string's finger side
    makes up their actual loss (reflection.loop_kernel); a flexible string's, kept non-negative,
    takes the string loss that is left once theirs is taken off, the bridge interpolator's low
    pass adding to the loop's, and so do the variable reads' (about (w dt)^2 / 8 each, at every
    fraction: taking it off too would give the finger's loss pulse a wide shallow lobe whose sum,
    the partials' loss, its trimming would change by several per cent)."""
    length, c = string.length, string.wave_speed
    bridge_k, gap_k = reflection.Kernel(bridge[0], np.array(bridge[1])), reflection.Kernel(gap[0], np.array(gap[1]))
    flexible = string.inharmonicity == 0.0
    read_k = reflection.delay_kernel(READ_STEP + 1.0, 0)       # a variable read at fraction 0

    def log_excess(omega_dt):
        omega = omega_dt / dt
        k, _ = string.transverse_propagation(omega)
        loss = _loop_loss(string, omega)
        if flexible:
            supplied = (bridge_k.loss(omega_dt) - reflection.delay_kernel(tau_b, 1).loss(omega_dt)
                        + crossings * gap_k.loss(omega_dt))
            loss = np.maximum(loss - supplied, 0.0)
        return -1j * (2 * k * length - omega * 2 * length / c) - loss

    others = () if flexible else (bridge_k,) + (gap_k,) * crossings + (read_k,) * reads
    return reflection.loop_kernel(log_excess, tau, min_lag=1, sign=-1.0, others=others)


@lru_cache(maxsize=32)      # one design per string and time step, not one per run of a sweep
def _gap_kernel(string: String, dt: float, steps: int) -> reflection.Kernel:
    """The transverse gap between neighbouring contacts, ``steps`` steps long: the string's own
    loss over the gap, loss(w) dx / 2L, as the two non-negative taps a, b (lags steps, steps + 1)
    that match it at w = 0 and at the Nyquist frequency (docs/model.md, "Gaps")."""
    share = steps / (2 * string.length / (string.wave_speed * dt))        # dx / 2L
    ends = np.exp(-share * _loop_loss(string, np.array([0.0, np.pi]) / dt))
    return reflection.Kernel(lag=steps, taps=np.array([0.5 * (ends[0] + ends[1]), 0.5 * (ends[0] - ends[1])]))


def _centroid(kernel: reflection.Kernel) -> float:
    """Low-frequency delay [samples] of a kernel with taps of one sign."""
    return kernel.lag + float(np.arange(kernel.taps.size) @ kernel.taps / kernel.taps.sum())


BRIDGE_LOSS_CORNER = 2 * np.pi * 0.25     # w dt above which the bridge side's loss levels off


def _bridge_loss(string: String, omega_dt, dt: float, share: float) -> np.ndarray:
    """The bridge side's share of the loop loss [Np]: ``share`` loss(w') with w' = w_c tanh(w / w_c),
    w_c = BRIDGE_LOSS_CORNER: the loss of the bridge-side length of string up to a few kHz (1 %
    less at 0.06 fs), levelling off towards the Nyquist frequency, where a loss still rising
    would give the pulse 1/t^2 tails; the finger side supplies the rest of the loop loss."""
    corner = BRIDGE_LOSS_CORNER
    return share * _loop_loss(string, corner * np.tanh(np.asarray(omega_dt) / corner) / dt)


@lru_cache(maxsize=32)
def _bridge_kernel(string: String, dt: float, tau: float, share: float) -> reflection.Kernel:
    """The transverse bridge side: delay ``tau`` [samples], sign -1, and the loss of the
    bridge-side string (_bridge_loss; no dispersion: that is lumped on the finger side), a
    zero-phase pulse, non-negative for a smooth loss."""
    return reflection.loop_kernel(lambda omega_dt: -_bridge_loss(string, omega_dt, dt, share) + 0j,
                                  tau, min_lag=1, sign=-1.0)


@lru_cache(maxsize=128)     # two per bow position (bridge and finger side), not two per run of a sweep
def _torsional_kernel(loss: float, tau: float, others: tuple = ()) -> reflection.Kernel:
    """A torsional end: delay ``tau`` [samples], sign -1, and the frequency-independent loss
    ``loss`` [Np] (the whole torsional loop loses pi / q, so that every torsional partial has the
    quality q; docs/model.md)."""
    return reflection.loop_kernel(lambda omega_dt: np.full(omega_dt.shape, -loss, complex),
                                  tau, min_lag=1, sign=-1.0, others=others)


def _edge_minimum(distance: float, delay: float, need: float, step: float) -> float:
    """The least distance [m] from a bow's edge to an end whose section, now ``distance`` [m] with
    a round trip of ``delay`` samples, gives its kernel the ``need`` samples it needs: each metre
    more adds 2 / ``step`` samples (step = c dt [m])."""
    return distance + (need - delay) * step / 2


def _too_close(beta: float, edge: str, distance: float, minimum: float, why: str = "") -> ParameterError:
    return ParameterError("beta", beta, f"puts the bow's {edge}-side edge {distance * 1e3:.3g} mm from the {edge}; "
                          f"it must be at least {minimum * 1e3:.3g} mm{why} (move the bow or narrow it)")


def _finger_too_short(beta: float, distance: float, minimum: float, room: float, sample_rate: float) -> ParameterError:
    """The refusal of a finger side shorter than the ``minimum`` [m] that the transverse loop
    filter needs, or, when that is more than any bow position leaves (``room`` [m]: the string
    less the bow's width and a still bow's shortest bridge side; a moving bow leaves less, and
    its travel can be cut), of the sample rate: at a low rate a stiff string's loop filter spreads
    over more samples than the string holds."""
    if minimum <= room:
        return _too_close(beta, "finger", distance, minimum,
                          ", the delay that this string's loop filter (its stiffness and damping) needs")
    return ParameterError("sample_rate", sample_rate, f"is too low for this string's loop filter (its stiffness and "
                          f"damping): it needs {minimum * 1e3:.3g} mm of string between the bow and the finger, and no "
                          f"bow position leaves more than {room * 1e3:.3g} mm (raise the sample rate)")


def _torsion_too_short(sample_rate: float, loop: float, travel: float, reads: tuple, side: float,
                       ratio: float, m: int) -> ParameterError:
    """The refusal of a sample rate at which the torsional finger side, ``side`` = loop -
    bridge - reads[0] - travel - reads[1] samples (``travel``: a moving bow's extra), is shorter
    than m = reflection.minimum_delay(1) samples. The bow's centre is nearer the bridge (beta < 0.5), so
    the side is short only where the bridge side is held at m: then every delay but m and the
    reads scales with the rate, and the side reaches m at ``sample_rate`` x (2 m + reads[0] +
    reads[1]) / (loop - travel); for a still bow 4 f0 c_t / c, a torsional loop of four steps."""
    least = sample_rate * (2 * m + sum(reads)) / (loop - travel)
    return ParameterError("sample_rate", sample_rate, f"gives the torsional waves (c_t = {ratio:g} c) a round trip "
                          f"2 L / c_t of {loop:.3g} steps, {side:.3g} of them between the bow and the finger, which "
                          f"needs at least {m}: the sample rate must be at least {least:.6g} Hz")


def _check_travel_rate(motion: Gesture, loop: float, sample_rate: float) -> None:
    """Refuse a beta curve whose reads could change their delay by more than MAX_READ_RATE
    samples in a step (|d beta / dt| 2 L / c per step: beyond f0 MAX_READ_RATE per second the
    read would skip samples; docs/model.md, "A moving bow"), at any time of the curve."""
    rate, limit = motion.beta.max_rate(), MAX_READ_RATE * sample_rate / loop
    if rate > limit:
        raise ParameterError("beta", motion.beta.describe(), f"moves at up to {rate:.3g} per second; at most "
                             f"{limit:.3g} per second (f0 / 2: the bow crosses half the string in a period)")


def make_plan(string: String, bow: Bow, motion: Gesture, friction: FrictionModel, start: str = "helmholtz",
              duration: float = 1.0, sample_rate: float | None = None, record: str = "all",
              decimate: int = 1) -> Plan:
    """Check the combination and build the plan (see the module docstring for the scheme).
    ``motion`` gives speed and force; its beta, when it moves, the bow's position (``bow.beta``
    its value at t = 0), and its tilt slope the weights (``bow`` then flat)."""
    if start not in STARTS:
        raise ParameterError("start", start, "known: " + ", ".join(STARTS))
    if record not in RECORD:
        raise ParameterError("record", record, "known: " + ", ".join(RECORD))
    if isinstance(decimate, bool) or not isinstance(decimate, (int, np.integer)) or decimate < 1:
        raise ParameterError("decimate", decimate, "must be a whole number >= 1")
    duration = check_range("duration", duration, 0.0, MAX_DURATION, lo_open=True, unit="s")
    c, length = string.wave_speed, string.length
    steps_per_gap = 1
    if bow.hairs > 1:
        natural = c / bow.spacing
        if natural > MAX_SAMPLE_RATE:
            raise ParameterError("width", bow.width, f"gives {bow.hairs} hairs a spacing of {bow.spacing * 1e3:.3g} mm "
                                 f"and a sample rate c / spacing = {natural:.3g} Hz; the spacing must be at least "
                                 f"{c / MAX_SAMPLE_RATE * 1e3:.3g} mm (sample rate <= {MAX_SAMPLE_RATE:g} Hz)")
        if sample_rate is not None:
            steps_per_gap = round(check_range("sample_rate", sample_rate) / natural)
            if not (1 <= steps_per_gap <= MAX_STEPS_PER_GAP
                    and math.isclose(sample_rate, steps_per_gap * natural, rel_tol=1e-9)
                    and steps_per_gap * natural <= MAX_SAMPLE_RATE):
                raise ParameterError("sample_rate", sample_rate,
                                     f"is fixed by the bow for hairs > 1: k c / spacing, k = 1..{MAX_STEPS_PER_GAP} "
                                     f"steps per contact spacing: {natural:.6g} Hz x k, at most {MAX_SAMPLE_RATE:g} Hz")
        sample_rate = steps_per_gap * natural
    elif sample_rate is None:
        sample_rate = c / DEFAULT_SPACING
    else:
        sample_rate = check_range("sample_rate", sample_rate, MIN_SAMPLE_RATE, MAX_SAMPLE_RATE, unit="Hz")
    if duration * sample_rate < MIN_STEPS:
        raise ParameterError("duration", duration, f"gives {duration * sample_rate:.3g} time steps at "
                             f"{sample_rate:.6g} Hz; a run needs at least {MIN_STEPS} ({MIN_STEPS / sample_rate:.3g} s)")
    dt = 1.0 / sample_rate
    positions = bow.positions(length)
    step = c * dt                                               # m per step
    motion.check_extents()
    if bow.hairs == 1 and motion.tilt is not None and motion.tilt.extent() != (0.0, 0.0):
        raise ParameterError("tilt", motion.tilt.describe(), "a point bow (hairs 1) has no tilt; its slope must stay 0")
    # the bridge side is checked at the gesture's smallest beta, the finger side at its largest
    beta_lo, beta_hi = motion.beta.extent() if motion.moving else (bow.beta, bow.beta)
    near, far = replace(bow, beta=beta_lo).positions(length), replace(bow, beta=beta_hi).positions(length)
    moving = beta_hi > beta_lo
    reads_b, reads_f = (READ_STEP, READ_STEP) if moving else (0.0, 0.0)     # fixed steps of the reads
    shortest = reflection.minimum_delay(1)                      # samples: the bridge side, a torsional end
    tau_lo = 2 * near[0] / step                                 # transverse bridge round trip [samples]
    tau_hi = 2 * far[0] / step                                  # (the same at the largest beta)
    tau_b = tau_lo - reads_b                                    # the bridge kernel's share of it
    if tau_b < shortest:                                        # (also a bow reaching over the bridge)
        raise _too_close(beta_lo, "bridge", near[0], _edge_minimum(near[0], tau_b, shortest, step))
    crossings = 2 * (bow.hairs - 1)                             # gaps crossed per round trip
    gap = _gap_kernel(string, dt, steps_per_gap)
    tau_f = 2 * length / step - tau_hi - reads_f - crossings * _centroid(gap)
    loop = 2 * length / step                                    # transverse loop delay [samples]
    # The bridge kernel needs no refusal of its own: with tau_b >= shortest its zero-phase loss
    # pulse is trimmed to fit the delay (reflection.loop_kernel), and the finger side supplies the
    # loss that the trimmed pulse lacks. The finger side is longer than the bridge side (beta < 0.5),
    # so the bow never reaches over the finger; its filter is refused where it needs more.
    bridge = [_bridge_kernel(string, dt, tau_b, tau_b / loop)]
    try:
        finger = [_finger_kernel(string, dt, tau_f, bridge[0], tau_b, gap, crossings, TRAVEL_READS if moving else 0)]
    except reflection.DelayTooShort as e:
        room = length - (far[-1] - far[0]) - shortest * step / 2    # a still bow's most: less the bow, the bridge side
        raise _finger_too_short(beta_hi, length - far[-1], _edge_minimum(length - far[-1], tau_f, e.minimum, step),
                                room, sample_rate) from None
    inv_ratio = [1.0]
    impedances, gaps = [string.impedance], [gap]
    if string.torsion is not None:                              # one torsional node at the bow's centre
        ratio = string.torsion.speed_ratio
        tau_bt = max(2 * near.mean() / step / ratio - reads_b, shortest)     # to the node
        loop_t = loop / ratio                                   # whole torsional loop = 2L / c_t
        loss_t = math.pi / string.torsion.q                     # Np per torsional round trip
        travel_t = (tau_hi - tau_lo) / ratio                    # a moving bow's extra torsional round trip
        tau_ft = loop_t - tau_bt - reads_b - travel_t - reads_f
        if tau_ft < shortest:
            raise _torsion_too_short(sample_rate, loop_t, travel_t, (reads_b, reads_f), tau_ft, ratio, shortest)
        bridge.append(_torsional_kernel(loss_t * tau_bt / loop_t, tau_bt))
        finger.append(_torsional_kernel(loss_t * (1 - tau_bt / loop_t), tau_ft))
        impedances.append(string.torsion.impedance)             # no torsional gaps: solved within the step
        inv_ratio.append(1.0 / ratio)
    travel = None
    if moving:
        inv = np.array(inv_ratio)
        travel = Travel(beta_lo=beta_lo, samples_per_beta=loop, force_delay=tau_lo / 2,
                        bridge_lead=tau_b, finger_lead=tau_f, inv_ratio=inv, span=(tau_hi - tau_lo) * inv)
    steps = np.arange(int(round(duration * sample_rate)))
    controls = motion.sample(steps * dt)
    if travel is not None:
        _check_travel_rate(motion, loop, sample_rate)
    return Plan(string=string, bow=bow, motion=motion, friction=friction, start=start, duration=duration,
                sample_rate=sample_rate, positions=positions, v_bow=controls.speed, f_bow=controls.force,
                impedances=tuple(impedances), bridge=tuple(bridge), finger=tuple(finger), gaps=tuple(gaps),
                force=reflection.delay_kernel(tau_lo / 2, min_lag=0),
                every=decimate if record == "all" else 0, beta_bow=controls.beta, tilt_bow=controls.tilt,
                travel=travel, travel_extras=travel.extras(motion, steps, dt) if travel else np.zeros((3, 0)))


def empty_outputs(plan: Plan) -> dict:
    """Zeroed output arrays that an engine fills (engines.Engine): bridge_force (n_steps,); velocity, friction_force,
    state and, for a thermal law, temperature (n_rec, N), n_rec = 0 when only the bridge force is
    recorded (temperature (0, N) for other laws)."""
    n_rec = 0 if plan.every == 0 else -(-plan.n_steps // plan.every)
    n_pts = plan.bow.hairs
    return {"bridge_force": np.zeros(plan.n_steps), "velocity": np.zeros((n_rec, n_pts), np.float32),
            "friction_force": np.zeros((n_rec, n_pts), np.float32), "state": np.zeros((n_rec, n_pts), np.int8),
            "temperature": np.zeros((n_rec if plan.friction.thermal else 0, n_pts), np.float32)}
