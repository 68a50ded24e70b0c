"""Thermal friction (friction/thermal.py) on the numba engine: the heat balance of each contact
stepped after the step's friction solves (heat_steps), the friction at the temperature of the
start of the step (Euphonics 9.6.2), and the laws' CompiledLaw (``LAW``): the plastic law
(|f| = kappa mu(T) F while slipping) and the enhanced law (f = kappa F KY(T) h(|dv|), with the
hysteresis rule), told apart by ThermalParams.plastic.

Each point keeps ``fstate``: the contact temperature rise T [K], the last sliding speed (the
enhanced law's Newton warm start), the last step's heat power, the last step's temperature
change (the implicit solve starts from T plus that change), the diffusion modes s_j
(docs/friction-thermal.md 2.4) and sum_j decay_j s_j, the modes' share of the next step's
substrate temperature (zero with the modes at rest).
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np
from numba import njit

from ...friction.thermal import ThermalFriction, mode_steps
from .friction_rate import TERMS, curve_params, slip_branch, solve_rate_curve
from .law import CompiledLaw

# fstate columns
TEMPERATURE, SLIP, POWER, RISE, STORED, MODES = 0, 1, 2, 3, 4, 5
# ``thermal`` scalars: kappa (run / calibration area ratio), p_cal [Pa], C / dt [W/(m^2 K)],
# rho c delta / (pi a) [J/(m^3 K)], 1 / l [1/m], dt [s], 1 / table step [1/K], G = 1 / (sum of the
# gains) [W/(m^2 K)], 1 / (C / dt + G) [m^2 K/W] (the sticking contact's balance)
KAPPA, P_CAL, C_DT, CONVEY, INV_L, DT, INV_T_STEP, G_STICK, INV_STICK = range(9)
# ``modes`` rows: per-step decay exp(-lambda_j dt), gain (w_j / e) (1 - exp(-lambda_j dt)) / lambda_j [m^2 K/W]
# of the modes whose state is kept (``pack``: those that decay below rounding in a step are not)
DECAY, BETA = range(2)


class ThermalParams(NamedTuple):
    """A thermal law for ``contact``: plastic (the original law) or not (the enhanced law, whose
    h(v) is ``curve``, curve_params, with h(0) = ``mu_s``); the ``thermal`` scalars, the mu(T) or
    KY(T) table (uniform in T from 0) and the ``modes`` rows (layouts above)."""

    plastic: bool
    curve: np.ndarray
    mu_s: float
    thermal: np.ndarray
    table: np.ndarray
    modes: np.ndarray


@lru_cache(maxsize=16)
def pack(model: ThermalFriction, dt: float) -> ThermalParams:
    """``model`` at time step ``dt`` [s] for ``contact``. A mode that decays below rounding within
    one step holds only the last step's input, and its share of the next step's substrate
    temperature (decay x that input) is below rounding: its gain stays in the conductance, its
    state is not kept (the results change below rounding: tests/test_thermal.py)."""
    c = model.contact
    decay, gain = mode_steps(c, dt)
    step, table = model.calibration(dt)
    conductance = 1.0 / gain.sum()
    held = decay >= np.finfo(float).eps
    thermal = np.array([model.kappa, c.yield_scale, c.heat_capacity / dt, c.conveyor, 1.0 / c.washout_length,
                        dt, 1.0 / step, conductance, 1.0 / (c.heat_capacity / dt + conductance)])
    h = model.velocity_factor
    curve, mu_s = (np.zeros(TERMS), 0.0) if h is None else (curve_params(h), h.mu_static)
    return ThermalParams(h is None, curve, mu_s, thermal, table, np.stack([decay[held], gain[held]]))


def n_state(model: ThermalFriction, dt: float) -> int:
    """The fstate columns: the scalars above and one per diffusion mode kept."""
    return MODES + pack(model, dt).modes.shape[1]


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def solve_coulomb(mu, u, y, normal):
    """(friction force, state) for a coefficient fixed within the step (the plastic law of the
    original thermal model): stick while |u| <= y mu F, else slip at |f| = mu F. Unique."""
    if abs(u) <= y * mu * normal:
        return -u / y, 0
    direction = 1 if u < 0.0 else -1
    return direction * mu * normal, direction


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def table_value(table, inv_step, t):
    """(value, slope) of a table uniform in T from 0 with spacing 1 / ``inv_step`` [K], linear
    between nodes and clamped beyond its ends."""
    x = t * inv_step
    if x <= 0.0:
        return table[0], 0.0
    k = int(x)
    if k >= table.size - 1:
        return table[table.size - 1], 0.0
    d = table[k + 1] - table[k]
    return table[k] + (x - k) * d, d * inv_step


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def _above_root(table, inv_step, dn, r, p, k):
    """Whether node k of the table lies above the root of implicit_temperature's F: F(k / inv_step)
    > 0, tested as dn k - inv_step (p m_k + r) > 0 (no division)."""
    return dn * k - inv_step * (p * table[k] + r) > 0.0


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def _interval_root(table, inv_step, dn, r, p, k):
    """The root of F's line on table interval k (m = table[k] + (T inv_step - k) d; flat, d = 0,
    on the last node's interval, which extends beyond the table's end)."""
    d = table[k + 1] - table[k] if k < table.size - 1 else 0.0
    return (r + p * (table[k] - k * d)) / (dn - p * d * inv_step)


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def implicit_temperature(table, inv_step, dn, r, p, guess):
    """The root T >= 0 of F(T) = dn T - p m(T) - r = 0, p > 0, m the table (decreasing; linear
    between nodes k / inv_step, flat beyond the last): F increases strictly and F(0) < 0 unless
    r + p m(0) <= 0 (then T = 0), so the root is unique (docs/friction-thermal.md 2.4). One Newton
    step from ``guess`` solves the line of guess's interval exactly; if that root lies on another
    interval, a walk over the nodes from there (no division; F's sign at a node brackets the
    root) finds the interval whose line is solved."""
    last = table.size - 1
    if r + p * table[0] <= 0.0:
        return 0.0
    k = min(int(max(guess, 0.0) * inv_step), last)
    t = _interval_root(table, inv_step, dn, r, p, k)
    root_k = min(int(max(t, 0.0) * inv_step), last)
    if root_k == k:
        return t
    k = root_k
    while _above_root(table, inv_step, dn, r, p, k):       # ends: F(0) < 0
        k -= 1
    while k < last and not _above_root(table, inv_step, dn, r, p, k + 1):
        k += 1
    return _interval_root(table, inv_step, dn, r, p, k)


SERIES_LIMIT = 0.01      # washout_factor's series below this argument (the term left out, x^7 / 7!, < 2e-18)


@njit(cache=True, fastmath=True, error_model='numpy', _nrt=False, inline='always')
def washout_factor(x):
    """exp(-x) for x >= 0: by its Taylor series to x^6 where x < SERIES_LIMIT, else by exp. The
    wash-out of one step, x = |dv| dt / l, is below the limit for |dv| < 0.01 l / dt (2.7 m/s on
    the 6-hair cello D's step of 9.9 us); there the series is within rounding of exp (the term
    left out is below 2e-18) and cheaper than the library's exp (tests/test_thermal.py;
    benchmarks/RESULTS.md, "Session 10: the enhanced-thermal kernel")."""
    if x < SERIES_LIMIT:
        return 1.0 - x * (1.0 - x * (1.0 / 2 - x * (1.0 / 6 - x * (1.0 / 24 - x * (1.0 / 120 - x * (1.0 / 720))))))
    return np.exp(-x)


@njit(cache=True, fastmath=True, error_model='numpy', _nrt=False, inline='always')
def _advance_modes(modes, fstate, i, flux, washout):
    """Advance contact i's diffusion modes by one step under the heat flux ``flux`` [W/m^2] and
    the wash-out factor; return the next step's sum_j decay_j s_j, summed in the same pass."""
    stored = 0.0
    for j in range(modes.shape[1]):
        s = washout * (modes[DECAY, j] * fstate[i, MODES + j] + modes[BETA, j] * flux)
        fstate[i, MODES + j] = s
        stored += modes[DECAY, j] * s
    return stored


@njit(cache=True, fastmath=True, error_model='numpy', _nrt=False)
def heat_steps(thermal, table, modes, fstate):
    """Advance every contact's temperature by one step (docs/friction-thermal.md 2.4), after all
    the step's friction solves (each used the temperature at the start of the step): a layer of
    heat capacity C with conveyor loss rho c delta |dv| / (pi a), over a substrate whose
    1 / sqrt(pi t) memory is a sum of exponential modes fstate[i, MODES:], each integrated
    exactly over the step (decay modes[DECAY], gain modes[BETA]) and then washed out of the
    contact by exp(-|dv| dt / l) (washout_factor; first-order splitting). Per contact,
    fstate[i, SLIP] is |dv| [m/s] and fstate[i, POWER] the P [W/m^2] such that the heat flux is
    P m(T) (zero when |dv| is). Implicit in the heat source, so stable at any slip speed. A
    sticking contact (no wash-out, no source) takes no division, and its modes no wash-out
    factor (exactly 1). Each mode update also sums the next step's fstate[i, STORED] =
    sum_j decay_j s_j, so one pass over the modes per step. One call for all contacts, so that
    their updates overlap."""
    for i in range(fstate.shape[0]):
        speed, power = fstate[i, SLIP], fstate[i, POWER]
        stored = fstate[i, STORED]
        heat = thermal[C_DT] * fstate[i, TEMPERATURE]
        if speed == 0.0:
            washout, g = 1.0, thermal[G_STICK]
            t = max((heat + stored * g) * thermal[INV_STICK], 0.0)
        else:
            washout = washout_factor(speed * thermal[INV_L] * thermal[DT])
            stored *= washout
            g = thermal[G_STICK] / washout
            dn = thermal[C_DT] + thermal[CONVEY] * speed + g
            if power == 0.0:
                t = max((heat + stored * g) / dn, 0.0)
            else:
                t = implicit_temperature(table, thermal[INV_T_STEP], dn, heat + stored * g, power,
                                         fstate[i, TEMPERATURE] + fstate[i, RISE])
        flux = (t - stored) * g
        if speed == 0.0:                            # a literal 1: its multiply is folded away
            fstate[i, STORED] = _advance_modes(modes, fstate, i, flux, 1.0)
        else:
            fstate[i, STORED] = _advance_modes(modes, fstate, i, flux, washout)
        fstate[i, RISE] = t - fstate[i, TEMPERATURE]
        fstate[i, TEMPERATURE] = t


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def contact(params, u, y, normal, previous, fstate, i):
    """(friction force, state) at contact point i for a thermal law, at the temperature of the
    start of the step (Euphonics 9.6.2); leaves the sliding speed and the heat power in fstate
    for heat_steps (heat only where a loaded contact slips)."""
    thermal, table, plastic = params.thermal, params.table, params.plastic
    m, _ = table_value(table, thermal[INV_T_STEP], fstate[i, TEMPERATURE])
    kappa = thermal[KAPPA]
    if plastic:
        f, st = solve_coulomb(kappa * m, u, y, normal)
        s = 0.0 if st == 0 else abs(u + y * f)
    else:
        f, st, s = solve_rate_curve(params.curve, params.mu_s, u, y, normal * kappa * m, previous, fstate[i, SLIP])
    fstate[i, SLIP] = s
    fstate[i, POWER] = heat_power(plastic, thermal, f, st, s, normal, normal * kappa * m)
    return f, st


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def heat_power(plastic, thermal, f, st, s, normal, load):
    """The heat power P [W/m^2] of heat_steps at a contact with friction force f, state st, sliding
    speed s and normal force ``normal``; ``load`` is normal kappa m(T) (heat only where a loaded
    contact slips)."""
    if st == 0 or normal <= 0.0:
        return 0.0
    h = 1.0 if plastic else abs(f) / load        # the enhanced law's h(|dv|)
    return thermal[P_CAL] * s * h


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def load(params, fstate, i, normal):
    """(load, largest sticking force) [N] at point i within the step: kappa m(T) F at the
    temperature of the start of the step, and that load (plastic law) or h(0) times it."""
    thermal = params.thermal
    m, _ = table_value(params.table, thermal[INV_T_STEP], fstate[i, TEMPERATURE])
    fn = normal * thermal[KAPPA] * m
    return fn, (fn if params.plastic else params.mu_s * fn)


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def branch(params, u, y, load, state, guess):
    """A point held on a branch (law.CompiledLaw.branch): the plastic law's coefficient is fixed
    within the step (slip at f = state load while the sliding speed -state (u + y f) > 0), the
    enhanced law's h(v) is a rate curve (friction_rate.slip_branch)."""
    if params.plastic and state != 0:
        s = -state * u - y * load
        return state * load, 0.0, s, s > 0.0
    return slip_branch(params.curve, u, y, load, state, guess)


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def settle(params, fstate, i, f, state, speed, normal, load):
    """Point i's sliding speed and heat power for heat_steps, as ``contact`` leaves them."""
    fstate[i, SLIP] = speed
    fstate[i, POWER] = heat_power(params.plastic, params.thermal, f, state, speed, normal, load)



@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def end_step(params, fstate):
    """Every contact's heat balance advanced by the step (heat_steps)."""
    heat_steps(params.thermal, params.table, params.modes, fstate)


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def probe(params, fstate, i):
    """The contact temperature rise [K] that the step's friction uses."""
    return fstate[i, TEMPERATURE]


LAW = CompiledLaw("thermal", contact, end_step, probe, pack, n_state, load=load, branch=branch, settle=settle)
