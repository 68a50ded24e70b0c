"""The reference engine: plain Python for one run, to check the compiled engines.

It exists only to check them: it is slow (0.1 to 3 ms per step, more for longer reflection
kernels) and meant for tiny cases only, a few hundred to a few thousand steps. It follows the
scheme, not the numba engine's code:

* every wave leaving every contact point is kept, by step; the start condition (plan.buffers())
  supplies the waves that left the points before the first step;
* a wave crossing the gap to the neighbouring point, and a wave returning to an end point, is
  the explicit sum y[n] = sum_k taps[k] x[n - lag - k] over the gap's or the end's
  reflection.Kernel, x the waves that left the point it comes from;
* the friction at a point comes from all the intersections of its load line with the friction
  law, found on a grid and refined by scipy.optimize.brentq, of which the hysteresis rule of
  McIntyre, Schumacher & Woodhouse (1983) picks one;
* a thermal law (friction/thermal.py) reads its coefficient from the calibration table by
  numpy.interp at the temperature of the start of the step, and each contact's heat balance
  (docs/friction-thermal.md 2.4) is stepped with the diffusion modes as numpy arrays and the
  implicit temperature found by brentq;
* a moving bow (plan.Travel) passes the waves towards the bridge and towards the finger through
  reflection.delay_kernel at each step's delays (Travel.read_delays of Plan.travel_extras), and reads the bridge force
  from the wave leaving the bridge-side point the same way (Travel.bridge_force_delay); a
  changing tilt sets each point's share of the force per step.

Velocities in m/s, forces in N, admittances in s/kg.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..errors import ParameterError
from ..friction import RateCurve, ThermalFriction
from ..friction.thermal import PLASTIC, mode_steps
from ..plan import Plan
from ..reflection import delay_kernel
from .base import Engine

GRID = np.geomspace(1e-12, 1.5, 1500)   # sliding speeds searched, as fractions of their upper bound
BRENTQ_RTOL = 4 * np.finfo(float).eps


class _EndWaves:
    """The waves of one family that left an end point: step n < 0 from the start condition's
    doubled ring buffer (position n mod size), n >= 0 from ``later`` (filled as the run goes)."""

    def __init__(self, ring: np.ndarray, later: np.ndarray):
        self.size = ring.size // 2
        self.ring = ring
        self.later = later

    def __getitem__(self, n: int) -> float:
        if n >= 0:
            return self.later[n]
        if n <= -self.size:
            raise IndexError(f"step {n} is older than the start condition holds ({1 - self.size})")
        return self.ring[n % self.size]


def filtered(kernel, x, n: int) -> float:
    """y[n] = sum_k taps[k] x[n - lag - k] for a reflection.Kernel, summed exactly (math.fsum)."""
    return math.fsum(tap * x[n - kernel.lag - k] for k, tap in enumerate(kernel.taps))


def slip_speeds(curve: RateCurve, u: float, yf: float, direction: int) -> list[float]:
    """Every sliding speed s = |v - v_bow| > 0 where the load line v - v_bow = u + Y f meets the
    slipping branch f = direction mu(s) F of the law (direction 1: string slower than the bow,
    v - v_bow = -s; -1: faster, v - v_bow = s). u = v_h - v_bow, yf = Y F [m/s per unit mu]."""
    def mismatch(s):
        return -direction * s - u - yf * direction * curve.mu(s)

    top = abs(u) + yf * curve.mu_static          # |v - v_bow| = |u + Y f| cannot exceed this
    if top == 0.0:
        return []
    s = top * GRID
    r = mismatch(s)
    roots = list(s[r == 0.0])
    for i in np.flatnonzero(r[:-1] * r[1:] < 0.0):
        roots.append(brentq(lambda x: float(mismatch(x)), s[i], s[i + 1], xtol=1e-300, rtol=BRENTQ_RTOL))
    return roots


def friction(curve: RateCurve, u: float, y: float, normal: float, previous: int) -> tuple[float, int]:
    """(friction force [N], state) at one point: u = v_h - v_bow, y the point admittance, normal
    force [N], previous state (0 stick, 1 slip with the string slower than the bow, -1 faster).
    A slipping point keeps slipping while its branch has an intersection (the outermost one);
    otherwise it sticks if the sticking force is within mu_s F, and else slips where the load line
    meets the law, which it then does once only."""
    if previous != 0:
        speeds = slip_speeds(curve, u, y * normal, previous)
        if speeds:
            return previous * normal * float(curve.mu(max(speeds))), previous
    stick = -u / y
    if abs(stick) <= curve.mu_static * normal:
        return stick, 0
    found = [(d, s) for d in (1, -1) for s in slip_speeds(curve, u, y * normal, d)]
    if len(found) != 1:
        raise RuntimeError(f"expected one slipping intersection, found {found} (u = {u!r}, F = {normal!r})")
    (direction, speed), = found
    return direction * normal * float(curve.mu(speed)), direction


def branch(curve: RateCurve | None, u: float, y: float, load: float, direction: int):
    """(f, df/du, sliding speed) of one point held on a branch: ``direction`` 0 stick (f = -u / y),
    +-1 slip that way at the outermost root of slip_speeds (``curve`` None: the plastic law,
    f = direction load); None if that slipping root does not exist."""
    if direction == 0:
        return -u / y, -1.0 / y, 0.0
    if curve is None:
        s = -direction * u - y * load
        return (direction * load, 0.0, s) if s > 0.0 else None
    speeds = slip_speeds(curve, u, y * load, direction)
    if not speeds:
        return None
    s = max(speeds)
    slope = float(curve.slope(s))
    return direction * load * float(curve.mu(s)), -load * slope / (1.0 + y * load * slope), s


def coupled_forces(curve: RateCurve | None, u: np.ndarray, loads: np.ndarray, caps: np.ndarray, y: float,
                   y_t: float, states: np.ndarray, total: float, iterations: int = 60):
    """(forces, sliding speeds, states, S) of N points sharing one torsional motion: point i moves
    at u_i + y f_i + y_t S relative to the bow, S = sum f. For fixed branches S is the root of
    g(S) = S - sum f_i(u_i + y_t S), found by Newton's method from ``total`` (the last two steps'
    S extrapolated; bisection inside the bracket of the signs seen when a step leaves it or
    g' <= 0); a slipping point whose root vanishes sticks if |u_i + y_t S| <= y cap_i, else slips the other way; at a root, the
    sticking point furthest beyond that limit slips, and the solve goes on (docs/model.md,
    "Torsion between contacts"). ``states`` is changed in place."""
    n = u.size
    lo, hi, switches = -np.inf, np.inf, 0
    forces, speeds = np.zeros(n), np.zeros(n)
    for _ in range(iterations):
        arriving = u + y_t * total
        held = [branch(curve, arriving[i], y, loads[i], states[i]) for i in range(n)]
        vanished = [i for i, h in enumerate(held) if h is None]
        if vanished:
            i = vanished[0]
            states[i] = 0 if abs(arriving[i]) <= y * caps[i] else (1 if arriving[i] < 0.0 else -1)
            lo, hi, switches = -np.inf, np.inf, switches + 1
            continue
        forces, slopes, speeds = (np.array(col) for col in zip(*held))
        g, dg = total - math.fsum(forces), 1.0 - y_t * slopes.sum()
        if abs(g) <= 1e-14 * (abs(total) + np.abs(forces).sum()) or switches > 4 * n:
            excess = np.where(states == 0, np.abs(arriving) - y * caps, 0.0)
            if excess.max() <= 0.0 or switches > 4 * n:
                break
            worst = int(np.argmax(excess))
            states[worst] = 1 if arriving[worst] < 0.0 else -1
            lo, hi, switches = -np.inf, np.inf, switches + 1
            continue
        lo, hi = (total, hi) if g < 0.0 else (lo, total)
        new = total - g / dg if dg > 0.0 else total - g
        if not lo < new < hi:
            new = 0.5 * (lo + hi) if np.isfinite(lo) and np.isfinite(hi) else total - g
        total = new
    return forces, speeds, states, math.fsum(forces)


class _ThermalContacts:
    """The contact temperatures of a thermal law, one heat balance per point."""

    def __init__(self, model: ThermalFriction, dt: float, n_pts: int):
        self.model, self.dt = model, dt
        self.decay, self.gain = mode_steps(model.contact, dt)
        step, self.table = model.calibration(dt)
        self.grid = step * np.arange(self.table.size)
        self.h = model.velocity_factor
        self.temperature = np.zeros(n_pts)
        self.modes = np.zeros((n_pts, self.decay.size))

    def coefficient(self, t: float) -> float:
        """mu(T) or KY(T): the calibration table, linear between its nodes, clamped at its ends."""
        return float(np.interp(t, self.grid, self.table))

    def load(self, i: int, normal: float) -> float:
        """kappa m(T) F [N] at point i, T its temperature at the start of the step."""
        return self.model.kappa * self.coefficient(self.temperature[i]) * normal

    def friction(self, i: int, u: float, y: float, normal: float, previous: int) -> tuple[float, int]:
        """(friction force, state) at point i, then its temperature advanced by the step."""
        limit = self.load(i, normal)
        if self.model.law == PLASTIC:
            f, state = (-u / y, 0) if abs(u / y) <= limit else (math.copysign(limit, -u), -1 if u > 0 else 1)
        else:
            f, state = friction(self.h, u, y, limit, previous)
        self.advance(i, 0.0 if state == 0 else abs(u + y * f), normal)
        return f, state

    def advance(self, i: int, speed: float, normal: float) -> None:
        """Point i's heat balance over the step, at sliding speed ``speed`` [m/s] under ``normal`` [N]."""
        c = self.model.contact
        law_power = speed if self.model.law == PLASTIC else speed * float(self.h.mu(speed))
        power = c.yield_scale * law_power if normal > 0.0 else 0.0
        omega = math.exp(-speed * self.dt / c.washout_length)
        stored = omega * float(self.decay @ self.modes[i])
        b = omega * self.gain.sum()
        dn = c.heat_capacity / self.dt + c.conveyor * speed + 1.0 / b
        rhs = c.heat_capacity / self.dt * self.temperature[i] + stored / b

        def balance(t):
            return dn * t - power * self.coefficient(t) - rhs

        if power == 0.0:
            t = max(rhs / dn, 0.0)
        elif balance(0.0) >= 0.0:
            t = 0.0
        else:                       # the coefficient is at most table[0], so the root lies below top
            top = (rhs + power * self.table[0]) / dn
            t = top if balance(top) <= 0.0 else brentq(balance, 0.0, top, xtol=1e-13, rtol=BRENTQ_RTOL)
        self.modes[i] = omega * (self.decay * self.modes[i] + self.gain * (t - stored) / b)
        self.temperature[i] = t


def _coupled_step(plan: Plan, n: int, normals, arriving, contacts, adm, previous, guess, to_finger, to_bridge,
                  velocity, force, state, temperature) -> float:
    """Step n of a bow of several points with torsion: transverse waves at each point, the
    torsional ones at the bow from both ends, the forces from coupled_forces started from S =
    ``guess`` under the points' normal forces ``normals`` (N,) [N]; fills row n of the outputs and
    of the waves leaving, returns S."""
    n_pts = previous.size
    y, y_t = adm
    transverse = np.array([arriving(n, 0, i) for i in range(n_pts)])
    torsional = arriving(n, 1, 0)
    u = transverse.sum(axis=1) + sum(torsional) - plan.v_bow[n]
    if contacts is None:
        curve, loads, caps = plan.friction, normals, plan.friction.mu_static * normals
    else:
        temperature[n] = contacts.temperature
        loads = np.array([contacts.load(i, normals[i]) for i in range(n_pts)])
        curve = None if contacts.model.law == PLASTIC else contacts.h
        caps = loads if curve is None else curve.mu_static * loads
    f, speeds, states, total = coupled_forces(curve, u, loads, caps, y, y_t, previous.copy(), guess)
    if contacts is not None:
        for i in range(n_pts):
            contacts.advance(i, speeds[i], normals[i])
    force[n], state[n] = f, states
    velocity[n] = u + plan.v_bow[n] + y * f + y_t * total
    to_finger[n, 0] = transverse[:, 0] + y * f
    to_bridge[n, 0] = transverse[:, 1] + y * f
    to_finger[n, 1, -1] = torsional[0] + y_t * total
    to_bridge[n, 1, 0] = torsional[1] + y_t * total
    return total


def reference_run(plan: Plan) -> dict:
    """Run ``plan`` step by step; returns the arrays of run.run_plan's outputs: bridge_force
    (n_steps,) float64, and velocity, friction_force, temperature (float32) and state (int8),
    (n_rec, N) (temperature (0, N) for a rate curve)."""
    thermal = isinstance(plan.friction, ThermalFriction)
    if not (thermal or isinstance(plan.friction, RateCurve)):
        raise ParameterError("friction", plan.friction.name, "the reference engine runs rate-curve and thermal "
                             f"friction only, not a {type(plan.friction).__name__}")
    start = plan.buffers()
    n_steps, (n_fam, n_pts) = plan.n_steps, start.from_left.shape
    adm = 0.5 / np.asarray(plan.impedances)
    y = adm.sum()
    weights = plan.bow.weights[None, :]
    if plan.tilt_bow.size:              # the weight slope s: 1 + s (2 i / (N - 1) - 1)
        weights = weights + plan.tilt_bow[:, None] * np.linspace(-1.0, 1.0, n_pts)[None, :]
    normals = plan.f_bow[:, None] * weights / n_pts
    # every wave leaving a point, [step, family, point], towards the bridge and towards the finger
    to_bridge = np.full((n_steps, n_fam, n_pts), np.nan)
    to_finger = np.full((n_steps, n_fam, n_pts), np.nan)
    bridge_end = [_EndWaves(start.hist_b[f], to_bridge[:, f, 0]) for f in range(n_fam)]
    finger_end = [_EndWaves(start.hist_f[f], to_finger[:, f, -1]) for f in range(n_fam)]
    leaving_right = [[_EndWaves(np.tile(start.to_finger[f, i], 2), to_finger[:, f, i]) for i in range(n_pts)]
                     for f in range(n_fam)]
    leaving_left = [[_EndWaves(np.tile(start.to_bridge[f, i], 2), to_bridge[:, f, i]) for i in range(n_pts)]
                    for f in range(n_fam)]
    travel = plan.travel
    into_bridge, into_finger = bridge_end, finger_end       # what the end kernels read
    if travel is not None:                                  # after the moving bow's variable delays
        at_bridge, at_finger = np.full((n_steps, n_fam), np.nan), np.full((n_steps, n_fam), np.nan)
        into_bridge = [_EndWaves(start.at_bridge[f], at_bridge[:, f]) for f in range(n_fam)]
        into_finger = [_EndWaves(start.at_finger[f], at_finger[:, f]) for f in range(n_fam)]

    def arriving(n, f, i):
        """(from the bridge side, from the finger side) at point i, step n, family f (for the
        torsional family of a bow of several points: at the bow, i ignored)."""
        if i == 0 or f == len(plan.gaps):
            left = filtered(plan.bridge[f], into_bridge[f], n)
        else:
            left = filtered(plan.gaps[f], leaving_right[f][i - 1], n)
        if i == n_pts - 1 or f == len(plan.gaps):
            right = filtered(plan.finger[f], into_finger[f], n)
        else:
            right = filtered(plan.gaps[f], leaving_left[f][i + 1], n)
        return left, right

    bridge_force = np.empty(n_steps)
    velocity = np.empty((n_steps, n_pts))
    force = np.empty((n_steps, n_pts))
    state = np.empty((n_steps, n_pts), dtype=np.int8)
    temperature = np.zeros((n_steps if thermal else 0, n_pts))
    contacts = _ThermalContacts(plan.friction, plan.dt, n_pts) if thermal else None
    previous = start.state.copy()
    coupled = n_fam > len(plan.gaps) and n_pts > 1
    total = before = 0.0                        # S of the last step and of the one before
    for n in range(n_steps):
        if coupled:
            total, before = _coupled_step(plan, n, normals[n], arriving, contacts, adm, previous, 2 * total - before,
                                          to_finger, to_bridge, velocity, force, state, temperature), total
        for i in range(0 if coupled else n_pts):
            waves = np.array([arriving(n, f, i) for f in range(n_fam)])
            v_h = waves.sum()
            u = v_h - plan.v_bow[n]
            if thermal:
                temperature[n, i] = contacts.temperature[i]
                force[n, i], state[n, i] = contacts.friction(i, u, y, normals[n, i], previous[i])
            else:
                force[n, i], state[n, i] = friction(plan.friction, u, y, normals[n, i], previous[i])
            velocity[n, i] = v_h + y * force[n, i]
            to_finger[n, :, i] = waves[:, 0] + adm * force[n, i]
            to_bridge[n, :, i] = waves[:, 1] + adm * force[n, i]
        previous = state[n]
        to_bridge_force = plan.force
        if travel is not None:
            for f, (d_b, d_f) in enumerate(travel.read_delays(plan.travel_extras[:, n])):
                at_bridge[n, f] = filtered(delay_kernel(d_b, 0), bridge_end[f], n)
                at_finger[n, f] = filtered(delay_kernel(d_f, 0), finger_end[f], n)
            to_bridge_force = delay_kernel(travel.bridge_force_delay(plan.travel_extras[:, n]), 0)
        bridge_force[n] = 2.0 * plan.string.impedance * filtered(to_bridge_force, bridge_end[0], n)
    kept = slice(None, None, plan.every) if plan.every else slice(0)
    return {"bridge_force": bridge_force, "velocity": velocity[kept].astype(np.float32),
            "friction_force": force[kept].astype(np.float32), "state": state[kept],
            "temperature": temperature[kept if thermal else slice(0)].astype(np.float32)}


class ReferenceEngine(Engine):
    """reference_run behind the engine contract: a whole run in one block (it keeps every wave)."""

    name = "reference"

    def start(self, plan: Plan) -> list:
        return []                   # the blocks run so far: one at most

    def advance(self, state: list, block: Plan, outputs: dict) -> None:
        if state:
            raise RuntimeError("the reference engine runs a whole run in one block (block_unit None)")
        state.append(block.n_steps)
        for name, values in reference_run(block).items():
            outputs[name][...] = values
