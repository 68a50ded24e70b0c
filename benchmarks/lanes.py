"""SIMD lanes across sweep cells, measured: the 6-hair coupled friction-curve solve and the wave
part of a step, batched over L cells of one beta column, against the scalar kernel's own code.

    PYTHONPATH=src python3 benchmarks/lanes.py [--repeats N] [--lanes 4] [--duration 1.0]

An experiment for issue 13 item 3 (nothing of it is in the engines). Cells: cello D, beta 0.1,
6 hairs, the friction curve, Helmholtz start, the sweep's 20 forces (1 mN-2 N, log-spaced). The
cells of a column share every delay and reflection kernel (sweep/cell.py), so L of them can step
together with the lane index innermost in memory: the same wave arithmetic on L buffers, the
friction solve on L independent contact sets.

1. **The coupled solve.** ``lane_solver`` is engines/numba/kernel.py's ``solve_contacts`` with
   friction_rate.py's ``branch`` / ``slip_root`` / ``curve_mu`` (two exponential terms, no table:
   the friction curve) rewritten lane by lane: each phase a loop over the L lanes of straight-line
   arithmetic and selects, a lane that is done (or needs no root) masked, the outer iterations and
   the Newton steps run while any lane needs them (the max over lanes). Same operations in the same
   order per lane, so with libm's exp each lane's S, forces and branches equal the scalar solve's
   bit for bit. It is replayed on every step's contact inputs rebuilt from a recorded run
   (slip_cost.contact_inputs, the previous step's recorded branches and sliding speeds) and the
   scalar solve on the same steps by slip_cost's own compiled replay (make_replays). The script
   checks the agreement step by step (the scalar replay called one step at a time) and prints the
   largest relative difference of S and of the forces per lane and the branches that differ. CPU
   ns per cell-step, thread time, best of ``repeats``: the scalar replay of each cell, and the
   lanes (a) with np.exp (libm, called lane by lane: LLVM vectorises the rest around the calls) and
   (b) with ``exp_lanes``, a range reduction and polynomial that vectorises (its error against
   np.exp over the arguments the replays use is printed in ulp). The solve's divergence: lane-steps
   of curve evaluation executed against those the lanes needed.
2. **The wave part.** The per-step dot products of the reflection kernels (bridge and finger,
   both wave families, and the bridge force) at the plan's tap counts, and the ring-buffer writes:
   the kernel's own ``_dot`` per cell against the taps shared across lanes on buffers [2P, L].
3. **The projection.** Per cell of the column: the whole kernel's CPU time (slip_cost.recorded_run),
   the scalar solve's (its replay over every step), the rest (the difference); with lanes, the rest
   less the wave saving plus the lane solve per cell. Printed per group of L neighbouring forces
   (as a sweep would batch them) and over the column.

``--check-ir`` prints the vector operations of the compiled lane solve (<L x double> counts).
Results: benchmarks/RESULTS.md, "Session 11: SIMD lanes across cells, measured".
"""

from __future__ import annotations

import argparse
import os
import re
import time
from contextlib import contextmanager

import numba
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from slip_cost import contact_inputs, cpu_best, kernel_module, make_replays, print_table, recorded_run
from bowedstring.engines.numba.friction_rate import MU_INF, N_INTERVALS, N_TERMS, TERMS
from bowedstring.engines.numba.kernel import MAX_CONTACT_ITERATIONS, _dot
from bowedstring.engines.numba.friction_rate import NEWTON_ITERATIONS
from bowedstring.run import build_plan

SETTING = {"string": "cello-D", "beta": 0.1, "hairs": 6, "friction": "friction-curve"}
FORCES = np.geomspace(0.001, 2.0, 20)           # the sweep's forces (sweep_bench.py, friction-curve case)
SPREAD = (0, 9, 14, 19)                         # indices of a group spanning the regimes (lanes = 4)

# The lane buffer (lane_solver): rows of L lanes (the solve's scalars per lane, its masks as 1.0 /
# 0.0, the counts of curve evaluations executed and needed), then the contacts' rows (kernel.py's
# C_U ... C_SLOPE, C_TOTAL held in the rows PREV, PREV2), then the branches.
(TOTAL, LO, HI, SWITCHES, LAST, DG_LAST, STICKING, U_STICK, SIZE, G, DG, VANISHED, WORST, EXCESS, Q, YF, GUESS, S,
 RS, RMU, RSLOPE, MU, MU1, MU2, UI, PREV, PREV2, SUM, ACTIVE, ALL_STICK, EVAL, PENDING, SETTLED, LANDS, EXECUTED,
 NEEDED, N_ROWS) = range(37)
U, LOAD, CAP, FORCE, SPEED, AT, SLOPE, N_CONTACT_ROWS = range(8)

LN2_HI, LN2_LO = 6.93147180369123816490e-01, 1.90821492927058770002e-10      # ln 2 = LN2_HI + LN2_LO
LOG2E = 1.4426950408889634
EXP_FLOOR = -745.0                              # below: exp_lanes is 0 (np.exp: subnormals, < 5e-324 there)
TWO_52 = 2.0 ** 52
INV_FACTORIAL = tuple(1.0 / float(np.prod(np.arange(1, k + 1))) for k in range(14))


@intrinsic
def _exponent_bits(typingctx, t):
    """The double whose exponent field is the low 11 bits of t's significand (t = 2^52 + e,
    0 <= e < 2047 whole): 2.0 ** (e - 1023), from bit operations only (vectorisable)."""
    def codegen(context, builder, signature, args):
        bits = builder.bitcast(args[0], ir.IntType(64))
        return builder.bitcast(builder.shl(bits, ir.Constant(ir.IntType(64), 52)), ir.DoubleType())
    return types.float64(types.float64), codegen


@intrinsic
def pick(typingctx, condition, a, b):
    """``a if condition else b`` [float] as one LLVM select: both evaluated (as arguments are), no
    branch, so that a loop over lanes stays straight-line code that LLVM can pack."""
    def codegen(context, builder, signature, args):
        return builder.select(args[0], args[1], args[2])
    return types.float64(types.boolean, types.float64, types.float64), codegen


@njit(error_model='numpy', inline='always')
def exp_lanes(x):
    """exp(x) for x <= 0 by range reduction, x = k ln 2 + r with |r| <= ln 2 / 2 (Cody & Waite's
    two-part ln 2), the Taylor polynomial of degree 13 in r (truncation below 4e-18 relative),
    times 2^k in two factors (k down to -1075); 0 below EXP_FLOOR. Floating-point and bit
    operations only, no branch, so that a loop over lanes vectorises; differs from libm's exp at
    rounding level (measured: ``exp_error``)."""
    k = np.floor(x * LOG2E + 0.5)
    r = (x - k * LN2_HI) - k * LN2_LO
    c = INV_FACTORIAL
    p = c[13]
    p = p * r + c[12]
    p = p * r + c[11]
    p = p * r + c[10]
    p = p * r + c[9]
    p = p * r + c[8]
    p = p * r + c[7]
    p = p * r + c[6]
    p = p * r + c[5]
    p = p * r + c[4]
    p = p * r + c[3]
    p = p * r + c[2]
    p = p * r + c[1]
    p = p * r + c[0]
    k = max(k, -1075.0)
    half = np.floor(0.5 * k)
    value = p * _exponent_bits(TWO_52 + 1023.0 + half) * _exponent_bits(TWO_52 + 1023.0 + (k - half))
    return pick(x >= EXP_FLOOR, value, 0.0)


@njit(error_model='numpy', inline='always')
def exp_libm(x):
    """np.exp (libm's, the scalar kernel's)."""
    return np.exp(x)


def lane_solver(lanes, points, exp):
    """The compiled lane replay for ``lanes`` cells of ``points`` contacts (constants of the
    compiled code, so that every offset into the lane buffer is known) with the exponential ``exp``
    (exp_libm or exp_lanes): module docstring, item 1. Everything the solve reads and writes is
    one flat buffer (``buffer_size``): rows of L lanes, then the contacts (7, N, L), then the
    branches (N, L) as floats, so that LLVM can tell every access apart and pack the lanes."""
    L, N = lanes, points
    CB = N_ROWS * L                                 # the contacts
    SB = CB + N_CONTACT_ROWS * N * L                # the branches

    @njit(error_model='numpy', inline='always')
    def w_(r, l):
        return r * L + l

    @njit(error_model='numpy', inline='always')
    def c_(r, i, l):
        return CB + (r * N + i) * L + l

    @njit(error_model='numpy', inline='always')
    def s_(i, l):
        return SB + i * L + l

    @njit(error_model='numpy', inline='always')
    def any_row(b, r):
        hit = False
        for l in range(L):
            hit |= b[w_(r, l)] != 0.0
        return hit

    @njit(error_model='numpy', inline='always')
    def curve_lanes(amps, rates, mu_inf, b, at):
        """mu, mu', mu'' of the friction curve at row ``at`` into rows MU, MU1, MU2 (curve_mu's
        terms, in its order); counts the lane-steps executed and those PENDING needed."""
        for l in range(L):
            b[w_(MU, l)], b[w_(MU1, l)], b[w_(MU2, l)] = mu_inf, 0.0, 0.0
        for j in range(amps.size):
            a, inv_v = amps[j], rates[j]
            for l in range(L):
                e = a * exp(-b[w_(at, l)] * inv_v)
                b[w_(MU, l)] += e
                b[w_(MU1, l)] -= e * inv_v
                b[w_(MU2, l)] += e * inv_v * inv_v
        for l in range(L):
            b[w_(EXECUTED, l)] += 1.0
            b[w_(NEEDED, l)] += b[w_(PENDING, l)]

    @njit(error_model='numpy', inline='always')
    def newton_lanes(amps, rates, mu_inf, b):
        """friction_rate.slip_root's descent on the PENDING lanes from row S (its Newton loop)."""
        for _ in range(NEWTON_ITERATIONS):
            if not any_row(b, PENDING):
                return
            curve_lanes(amps, rates, mu_inf, b, S)
            for l in range(L):
                q, yf, s, pending = b[w_(Q, l)], b[w_(YF, l)], b[w_(S, l)], b[w_(PENDING, l)] != 0.0
                mu, slope, curve = b[w_(MU, l)], b[w_(MU1, l)], b[w_(MU2, l)]
                rs, rmu, rslope = b[w_(RS, l)], b[w_(RMU, l)], b[w_(RSLOPE, l)]
                gp = 1.0 + yf * slope
                step = (s - q + yf * mu) / gp
                new = s - step
                moves = pending & (gp > 0.0)
                done = moves & (new > 0.0) & (yf * curve * step * step <= 2e-16 * gp * new)
                b[w_(S, l)] = pick(moves, new, s)
                b[w_(RS, l)] = pick(done, new, rs)
                b[w_(RMU, l)] = pick(done, mu - step * (slope - 0.5 * step * curve), rmu)
                b[w_(RSLOPE, l)] = pick(done, slope - step * curve, rslope)
                b[w_(PENDING, l)] = pick(moves & (new > 0.0) & (not done), 1.0, 0.0)
        if any_row(b, PENDING):                 # out of iterations: the curve where the descent stopped
            curve_lanes(amps, rates, mu_inf, b, S)
            for l in range(L):
                pending = b[w_(PENDING, l)] != 0.0
                s, mu, slope = b[w_(S, l)], b[w_(MU, l)], b[w_(MU1, l)]
                rs, rmu, rslope = b[w_(RS, l)], b[w_(RMU, l)], b[w_(RSLOPE, l)]
                b[w_(RS, l)] = pick(pending, s, rs)
                b[w_(RMU, l)] = pick(pending, mu, rmu)
                b[w_(RSLOPE, l)] = pick(pending, slope, rslope)

    @njit(error_model='numpy', inline='always')
    def slip_root_lanes(amps, rates, mu_inf, b):
        """friction_rate.slip_root on the EVAL lanes at rows Q, YF, GUESS: rows RS, RMU, RSLOPE
        (RS -1: no root)."""
        for l in range(L):
            q, yf, guess, ev = b[w_(Q, l)], b[w_(YF, l)], b[w_(GUESS, l)], b[w_(EVAL, l)] != 0.0
            s = q - yf * mu_inf
            b[w_(S, l)], b[w_(RS, l)], b[w_(RMU, l)], b[w_(RSLOPE, l)] = s, -1.0, 0.0, 0.0
            first = ev & (s > 0.0) & (0.0 < guess) & (guess < s)     # the guess's step first
            b[w_(PENDING, l)] = pick(first, 1.0, 0.0)
            b[w_(GUESS, l)] = pick(first, guess, s)
        if any_row(b, PENDING):
            curve_lanes(amps, rates, mu_inf, b, GUESS)
            for l in range(L):
                q, yf, guess, s = b[w_(Q, l)], b[w_(YF, l)], b[w_(GUESS, l)], b[w_(S, l)]
                mu, slope, curve = b[w_(MU, l)], b[w_(MU1, l)], b[w_(MU2, l)]
                first, ev = b[w_(PENDING, l)] != 0.0, b[w_(EVAL, l)] != 0.0
                gp = 1.0 + yf * slope
                step = (guess - q + yf * mu) / gp
                landing = guess - step
                stepped = first & (gp > 0.0)
                no_root = stepped & (landing <= 0.0)
                closer = stepped & (not no_root) & (landing < s)
                done = closer & (yf * curve * step * step <= 2e-16 * gp * landing)
                s = pick(closer, landing, s)
                b[w_(S, l)] = s
                b[w_(RS, l)] = pick(done, landing, -1.0)
                b[w_(RMU, l)] = pick(done, mu - step * (slope - 0.5 * step * curve), 0.0)
                b[w_(RSLOPE, l)] = pick(done, slope - step * curve, 0.0)
                b[w_(PENDING, l)] = pick(ev & (s > 0.0) & (not (no_root | done)), 1.0, 0.0)
        else:
            for l in range(L):
                b[w_(PENDING, l)] = pick((b[w_(EVAL, l)] != 0.0) & (b[w_(S, l)] > 0.0), 1.0, 0.0)
        newton_lanes(amps, rates, mu_inf, b)

    @njit(error_model='numpy', inline='always')
    def predicted(speed, at, slope, ui, state, y):
        """kernel._predicted_speed from the point's speed, C_AT and C_SLOPE."""
        guess = speed - state * (1.0 + y * slope) * (ui - at)
        return pick(speed > 0.0, guess, 0.0)

    @njit(error_model='numpy')
    def solve_lanes(amps, rates, mu_inf, y, y_t, b):
        """kernel.solve_contacts on L lanes of the buffer ``b`` (contacts U, LOAD, CAP, SPEED,
        the branches and rows PREV, PREV2 filled): S per lane into row SUM, the forces, speeds
        and branches into the buffer."""
        for l in range(L):
            b[w_(TOTAL, l)] = 2.0 * b[w_(PREV, l)] - b[w_(PREV2, l)]
            b[w_(LO, l)], b[w_(HI, l)], b[w_(SWITCHES, l)] = -np.inf, np.inf, 0.0
            b[w_(LAST, l)], b[w_(DG_LAST, l)], b[w_(ACTIVE, l)] = np.nan, np.nan, 1.0
        for _ in range(MAX_CONTACT_ITERATIONS):
            if not any_row(b, ACTIVE):
                break
            for l in range(L):
                b[w_(STICKING, l)], b[w_(U_STICK, l)] = 0.0, 0.0
                b[w_(SIZE, l)], b[w_(VANISHED, l)] = abs(b[w_(TOTAL, l)]), -1.0
            for i in range(N):
                for l in range(L):
                    sticks, u, total = b[s_(i, l)] == 0.0, b[c_(U, i, l)], b[w_(TOTAL, l)]
                    sticking, u_stick, size = b[w_(STICKING, l)], b[w_(U_STICK, l)], b[w_(SIZE, l)]
                    b[w_(STICKING, l)] = pick(sticks, sticking + 1.0, sticking)
                    b[w_(U_STICK, l)] = pick(sticks, u_stick + u, u_stick)
                    b[w_(SIZE, l)] = pick(sticks, size + abs(u + y_t * total) / y, size)
            for l in range(L):
                sticking, total, u_stick = b[w_(STICKING, l)], b[w_(TOTAL, l)], b[w_(U_STICK, l)]
                all_stick = sticking == N
                b[w_(ALL_STICK, l)] = pick(all_stick, 1.0, 0.0)
                b[w_(G, l)] = total * (1.0 + sticking * y_t / y) + u_stick / y
                b[w_(DG, l)] = 1.0 + sticking * y_t / y
                stuck = -u_stick / (y + N * y_t)
                b[w_(TOTAL, l)] = pick((b[w_(ACTIVE, l)] != 0.0) & all_stick, stuck, total)
            for i in range(N):                  # each slipping point's root, until one vanishes
                for l in range(L):
                    st, total = b[s_(i, l)], b[w_(TOTAL, l)]
                    ev = (b[w_(ACTIVE, l)] != 0.0) & (b[w_(ALL_STICK, l)] == 0.0) & (st != 0.0) & (
                        b[w_(VANISHED, l)] < 0.0)
                    ui = b[c_(U, i, l)] + y_t * total
                    b[w_(EVAL, l)] = pick(ev, 1.0, 0.0)
                    b[w_(UI, l)], b[w_(Q, l)], b[w_(YF, l)] = ui, -st * ui, y * b[c_(LOAD, i, l)]
                    b[w_(GUESS, l)] = predicted(b[c_(SPEED, i, l)], b[c_(AT, i, l)], b[c_(SLOPE, i, l)], ui, st, y)
                if not any_row(b, EVAL):
                    continue
                slip_root_lanes(amps, rates, mu_inf, b)
                for l in range(L):
                    st, load, slope, s, mu = b[s_(i, l)], b[c_(LOAD, i, l)], b[w_(RSLOPE, l)], b[w_(RS, l)], b[w_(RMU, l)]
                    ev, vanished, ui = b[w_(EVAL, l)] != 0.0, b[w_(VANISHED, l)], b[w_(UI, l)]
                    g, dg, size = b[w_(G, l)], b[w_(DG, l)], b[w_(SIZE, l)]
                    force, speed, at, old_slope = b[c_(FORCE, i, l)], b[c_(SPEED, i, l)], b[c_(AT, i, l)], b[
                        c_(SLOPE, i, l)]
                    held = s > 0.0
                    f = st * mu * load
                    d = -load * slope / (1.0 + y * load * slope)
                    keep = ev & held
                    b[w_(VANISHED, l)] = pick(ev & (not held), float(i), vanished)
                    b[c_(FORCE, i, l)] = pick(keep, f, force)
                    b[c_(SPEED, i, l)] = pick(keep, s, speed)
                    b[c_(AT, i, l)] = pick(keep, ui, at)
                    b[c_(SLOPE, i, l)] = pick(keep, d, old_slope)
                    b[w_(G, l)] = pick(keep, g - f, g)
                    b[w_(DG, l)] = pick(keep, dg - y_t * d, dg)
                    b[w_(SIZE, l)] = pick(keep, size + abs(f), size)
            for i in range(N):                  # a vanished root: the rule's next branch
                for l in range(L):
                    hit = (b[w_(ACTIVE, l)] != 0.0) & (b[w_(VANISHED, l)] == i)
                    ui = b[c_(U, i, l)] + y_t * b[w_(TOTAL, l)]
                    st, cap, speed = b[s_(i, l)], b[c_(CAP, i, l)], b[c_(SPEED, i, l)]
                    after = pick(abs(ui) <= y * cap, 0.0, pick(ui < 0.0, 1.0, -1.0))
                    b[s_(i, l)] = pick(hit, after, st)
                    b[c_(SPEED, i, l)] = pick(hit, 0.0, speed)
            for l in range(L):                  # Newton's step on S
                active, vanished = b[w_(ACTIVE, l)] != 0.0, b[w_(VANISHED, l)] >= 0.0
                all_stick = b[w_(ALL_STICK, l)] != 0.0
                total, g, dg, size = b[w_(TOTAL, l)], b[w_(G, l)], b[w_(DG, l)], b[w_(SIZE, l)]
                lo, hi, last, dg_last = b[w_(LO, l)], b[w_(HI, l)], b[w_(LAST, l)], b[w_(DG_LAST, l)]
                switches = b[w_(SWITCHES, l)]
                restart = active & vanished
                newton = active & (not all_stick) & (not vanished)
                settled = all_stick | (newton & (abs(g) <= 1e-14 * size))
                moves = newton & (not settled)
                lo = pick(moves & (g < 0.0), total, lo)
                hi = pick(moves & (not g < 0.0), total, hi)
                new = pick(dg > 0.0, total - g / dg, total - g)
                inside = (lo < new) & (new < hi)
                bracket = pick((lo > -np.inf) & (hi < np.inf), 0.5 * (lo + hi), total - g)
                step = new - total
                lands = (moves & inside & (dg > 0.0) & (abs(step) <= 0.01 * abs(total - last))
                         & (abs((dg - dg_last) / (total - last)) * step * step <= 2e-15 * size))
                new = pick(inside, new, bracket)
                b[w_(SETTLED, l)] = pick(settled | lands, 1.0, 0.0)
                b[w_(LANDS, l)] = pick(lands, 1.0, 0.0)
                b[w_(LO, l)] = pick(restart, -np.inf, lo)
                b[w_(HI, l)] = pick(restart, np.inf, hi)
                b[w_(LAST, l)] = pick(moves, total, pick(restart, np.nan, last))
                b[w_(DG_LAST, l)] = pick(moves, dg, dg_last)
                b[w_(TOTAL, l)] = pick(moves, new, total)
                b[w_(SWITCHES, l)] = pick(restart, switches + 1.0, switches)
            for i in range(N):                  # a landing Newton step: the forces to first order
                for l in range(L):
                    st, total, old = b[s_(i, l)], b[w_(TOTAL, l)], b[w_(LAST, l)]
                    lands = (b[w_(LANDS, l)] != 0.0) & (st != 0.0)
                    speed, force, slope = b[c_(SPEED, i, l)], b[c_(FORCE, i, l)], b[c_(SLOPE, i, l)]
                    ui = b[c_(U, i, l)] + y_t * total
                    moved = predicted(speed, b[c_(AT, i, l)], slope, ui, st, y)
                    b[c_(SPEED, i, l)] = pick(lands, moved, speed)
                    b[c_(FORCE, i, l)] = pick(lands, force + slope * y_t * (total - old), force)
            for l in range(L):
                b[w_(WORST, l)], b[w_(EXCESS, l)] = -1.0, 0.0
            for i in range(N):                  # kernel._worst_stick
                for l in range(L):
                    e = abs(b[c_(U, i, l)] + y_t * b[w_(TOTAL, l)]) - y * b[c_(CAP, i, l)]
                    worst, excess = b[w_(WORST, l)], b[w_(EXCESS, l)]
                    beyond = (b[s_(i, l)] == 0.0) & (e > excess)
                    b[w_(WORST, l)] = pick(beyond, float(i), worst)
                    b[w_(EXCESS, l)] = pick(beyond, e, excess)
            for l in range(L):
                active, worst, switches = b[w_(ACTIVE, l)] != 0.0, b[w_(WORST, l)], b[w_(SWITCHES, l)]
                lo, hi, last = b[w_(LO, l)], b[w_(HI, l)], b[w_(LAST, l)]
                checked = active & (b[w_(SETTLED, l)] != 0.0) & (b[w_(VANISHED, l)] < 0.0)
                done = checked & ((worst < 0.0) | (switches > 4 * N))
                flip = checked & (not done)
                b[w_(WORST, l)] = pick(flip, worst, -1.0)
                b[w_(LO, l)] = pick(flip, -np.inf, lo)
                b[w_(HI, l)] = pick(flip, np.inf, hi)
                b[w_(LAST, l)] = pick(flip, np.nan, last)
                b[w_(SWITCHES, l)] = pick(flip, switches + 1.0, switches)
                b[w_(ACTIVE, l)] = pick(active & (not done), 1.0, 0.0)
            for i in range(N):
                for l in range(L):
                    hit = b[w_(WORST, l)] == i
                    st, speed = b[s_(i, l)], b[c_(SPEED, i, l)]
                    after = pick(b[c_(U, i, l)] + y_t * b[w_(TOTAL, l)] < 0.0, 1.0, -1.0)
                    b[s_(i, l)] = pick(hit, after, st)
                    b[c_(SPEED, i, l)] = pick(hit, 0.0, speed)
        for l in range(L):
            b[w_(SUM, l)] = 0.0
        for i in range(N):
            for l in range(L):
                sticks, force, speed = b[s_(i, l)] == 0.0, b[c_(FORCE, i, l)], b[c_(SPEED, i, l)]
                f = -(b[c_(U, i, l)] + y_t * b[w_(TOTAL, l)]) / y
                force = pick(sticks, f, force)
                b[c_(FORCE, i, l)] = force
                b[c_(SPEED, i, l)] = pick(sticks, 0.0, speed)
                b[w_(SUM, l)] += force

    @njit(error_model='numpy')
    def replay(amps, rates, mu_inf, y, y_t, steps, u, loads, caps, before, speeds, totals, b, s_out, f_out, st_out):
        """solve_lanes on the recorded inputs of ``steps`` (arrays (n, N, L), totals (n, L); the
        branches and speeds of the step before, as slip_cost's coupled replay): S, forces and
        branches per step into s_out, f_out, st_out ((n_steps, L), (n_steps, N, L))."""
        acc = 0.0
        for n in steps:
            for i in range(N):
                for l in range(L):
                    b[c_(U, i, l)], b[c_(LOAD, i, l)], b[c_(CAP, i, l)] = u[n, i, l], loads[n, i, l], caps[n, i, l]
                    b[c_(SPEED, i, l)] = speeds[n - 1, i, l]
                    b[s_(i, l)] = before[n - 1, i, l]
            for l in range(L):
                b[w_(PREV, l)], b[w_(PREV2, l)] = totals[n - 1, l], totals[n - 2, l]
            solve_lanes(amps, rates, mu_inf, y, y_t, b)
            for l in range(L):
                s_out[n, l] = b[w_(SUM, l)]
                acc += b[w_(SUM, l)]
            for i in range(N):
                for l in range(L):
                    f_out[n, i, l] = b[c_(FORCE, i, l)]
                    st_out[n, i, l] = b[s_(i, l)]
        return acc

    return replay, solve_lanes


def buffer_size(lanes, points):
    """Length of lane_solver's buffer."""
    return (N_ROWS + (N_CONTACT_ROWS + 1) * points) * lanes


@contextmanager
def slp_vectorize():
    """Numba's SLP vectoriser on (NUMBA_SLP_VECTORIZE, off by default) for what compiles inside:
    the lane loops, fully unrolled at a constant L, are packed by it. The tree's kernels keep
    their own compilation (loaded from the cache or compiled before)."""
    before = numba.config.SLP_VECTORIZE
    numba.config.SLP_VECTORIZE = 1
    try:
        yield
    finally:
        numba.config.SLP_VECTORIZE = before


def scalar_stepper(coupled):
    """slip_cost's compiled coupled replay called one step at a time, keeping each step's S,
    forces and branches (the reference of the agreement check)."""
    @njit(error_model='numpy')
    def each_step(params, y, y_t, steps, u, loads, caps, before, speeds, totals, state, contacts, force_row,
                  s_out, f_out, st_out):
        for k in range(steps.size):
            n = steps[k]
            s_out[n] = coupled(params, y, y_t, steps[k:k + 1], u, loads, caps, before, speeds, totals, state,
                               contacts)
            for i in range(state.size):
                f_out[n, i] = contacts[force_row, i]
                st_out[n, i] = state[i]
    return each_step


def exponential_terms(curve):
    """(amplitudes, 1 / v, mu_inf) of a rate curve packed by friction_rate.curve_params, which
    must be exponential terms only with no table (the friction curve): the lanes' curve."""
    n_terms = int(curve[N_TERMS])
    rows = curve[TERMS:TERMS + 5 * n_terms].reshape(n_terms, 5)
    if curve[N_INTERVALS] != 0 or np.any(rows[:, 0] != 0.0):
        raise ValueError("the lane prototype evaluates exponential terms only, without a table")
    return np.ascontiguousarray(rows[:, 1]), np.ascontiguousarray(rows[:, 4]), float(curve[MU_INF])


class Cell:
    """One recorded cell: its plan, run state, kernel CPU time [s] and contact inputs."""

    def __init__(self, force, duration, repeats):
        self.force = force
        self.plan = build_plan(**SETTING, force=force, duration=duration)
        self.state, outputs, self.kernel_s = recorded_run(self.plan, repeats)
        self.inputs = contact_inputs(self.state, outputs, True)
        st = self.inputs["states"]
        self.slipping = float(np.mean(~((st[2:] == 0).all(axis=1) & (st[1:-1] == 0).all(axis=1))))
        self.steps = np.arange(2, st.shape[0])


def lane_stack(cells, key, dtype=np.float64):
    """The cells' ``key`` input with the lane index innermost: (n, N, L) or (n, L)."""
    return np.ascontiguousarray(np.stack([c.inputs[key] for c in cells], axis=-1).astype(dtype))


def solve_group(cells, solvers, coupled, each_step, repeats):
    """Agreement and CPU time of the lane solves against the scalar replay on the cells of one
    group (module docstring, item 1); a dict of figures."""
    first = cells[0]
    params, y, y_t, steps = first.state.params, first.inputs["y"], first.inputs["y_t"], first.steps
    n_steps, n_pts, lanes = first.inputs["u"].shape[0], first.inputs["u"].shape[1], len(cells)
    contacts0 = np.zeros_like(first.state.waves.contacts)
    force_row = kernel_module(first.state.law).C_FORCE
    scalar_s, reference, lane_s = [], [], {}
    for cell in cells:
        c = cell.inputs
        args = (params, y, y_t, steps, c["u"], c["loads"], c["caps"], c["states"], c["speeds"], c["totals"])
        s_ref, f_ref, st_ref = np.zeros(n_steps), np.zeros((n_steps, n_pts)), np.zeros((n_steps, n_pts))
        each_step(*args, c["states"][0].copy(), contacts0.copy(), force_row, s_ref, f_ref, st_ref)
        reference.append((s_ref, f_ref, st_ref))
        timed = contacts0.copy()
        scalar_s.append(cpu_best(lambda: coupled(*args, c["states"][0].copy(), timed), repeats))
    u, loads, caps = lane_stack(cells, "u"), lane_stack(cells, "loads"), lane_stack(cells, "caps")
    before, speeds, totals = lane_stack(cells, "states"), lane_stack(cells, "speeds"), lane_stack(cells, "totals")
    amps, rates, mu_inf = exponential_terms(params.curve)
    row = {"forces [N]": ", ".join(f"{c.force:.3g}" for c in cells),
           "slipping steps": ", ".join(f"{100 * c.slipping:.0f}%" for c in cells),
           "scalar ns/cell-step": 1e9 * sum(scalar_s) / (steps.size * lanes)}
    for name, replay in solvers.items():
        buffer = np.zeros(buffer_size(lanes, n_pts))
        outs = (np.zeros((n_steps, lanes)), np.zeros((n_steps, n_pts, lanes)), np.zeros((n_steps, n_pts, lanes)))
        args = (amps, rates, mu_inf, y, y_t, steps, u, loads, caps, before, speeds, totals, buffer)
        with slp_vectorize():
            replay(*args, *outs)
        s_diff, f_diff, branches = 0.0, 0.0, 0
        for lane, (s_ref, f_ref, st_ref) in enumerate(reference):
            s_diff = max(s_diff, relative(outs[0][steps, lane], s_ref[steps]))
            f_diff = max(f_diff, relative(outs[1][steps, :, lane], f_ref[steps]))
            branches += int(np.sum(outs[2][steps, :, lane] != st_ref[steps]))
        executed, needed = (buffer[row * lanes:(row + 1) * lanes].sum() for row in (EXECUTED, NEEDED))
        row[f"{name}: max rel. diff S"], row[f"{name}: forces"] = s_diff, f_diff
        row[f"{name}: branches differing"] = branches
        row[f"{name}: curve lanes used"] = f"{100 * needed / max(executed, 1):.0f}%"
        lane_s[name] = cpu_best(lambda: replay(*args, *outs), repeats)
        row[f"{name} ns/cell-step"] = 1e9 * lane_s[name] / (steps.size * lanes)
    return row, scalar_s, lane_s


def relative(a, b):
    """Largest |a - b| / max(|b|, 1e-300) over the arrays; 0 where both are equal."""
    diff = np.abs(a - b)
    return float(np.max(np.where(diff == 0.0, 0.0, diff / np.maximum(np.abs(b), 1e-300)))) if diff.size else 0.0


def exp_error(low, count=1_000_000):
    """(largest, mean) |exp_lanes(x) - np.exp(x)| in ulp of np.exp(x) over ``count`` x evenly
    spaced on [low, 0]."""
    x = np.linspace(low, 0.0, count)
    mine, ref = _exp_grid(x), np.exp(x)
    ulp = np.abs(mine - ref) / np.spacing(ref)
    return float(ulp.max()), float(ulp.mean())


@njit(error_model='numpy')
def _exp_grid(x):
    out = np.empty_like(x)
    for k in range(x.size):
        out[k] = exp_lanes(x[k])
    return out


def wave_benches(lanes):
    """(scalar, lane) compiled loops over the wave part of a step (module docstring, item 2)."""
    L = lanes

    @njit(error_model='numpy')
    def scalar(n_steps, lags, taps, pads, force_lag, force_taps, hist_b, hist_f, noise):
        """Per step and family: the bridge and finger kernels' dot products (kernel._dot), the
        waves written back into the doubled ring buffers; then the bridge force's dot."""
        n_fam, kb, kf = lags.shape[1], taps[0].shape[1], taps[1].shape[1]
        size_b, size_f = hist_b.shape[1] // 2, hist_f.shape[1] // 2
        acc = 0.0
        for n in range(n_steps):
            pos_b, pos_f = n & (size_b - 1), n & (size_f - 1)
            for fam in range(n_fam):
                left = _dot(taps[0][fam], hist_b[fam], (n - lags[0, fam] - kb + 1) & (size_b - 1), pads[0, fam])
                right = _dot(taps[1][fam], hist_f[fam], (n - lags[1, fam] - kf + 1) & (size_f - 1), pads[1, fam])
                hist_b[fam, pos_b] = hist_b[fam, pos_b + size_b] = noise[n & 1023] + 0.5 * right
                hist_f[fam, pos_f] = hist_f[fam, pos_f + size_f] = noise[n & 1023] + 0.5 * left
            acc += _dot(force_taps, hist_b[0], (n - force_lag - force_taps.size + 1) & (size_b - 1), 0)
        return acc

    @njit(error_model='numpy', fastmath=True, inline='always')
    def dot_lanes(taps, buf, start, first, out):
        """out[l] = sum_j taps[j] buf[start + j, l] over j >= first: the taps shared by the lanes."""
        for l in range(L):
            out[l] = 0.0
        for j in range(first, taps.size):
            t = taps[j]
            for l in range(L):
                out[l] += t * buf[start + j, l]

    @njit(error_model='numpy')
    def lane(n_steps, lags, taps, pads, force_lag, force_taps, hist_b, hist_f, noise, left, right, force):
        """scalar's work on L cells at once, buffers (F, 2P, L)."""
        n_fam, kb, kf = lags.shape[1], taps[0].shape[1], taps[1].shape[1]
        size_b, size_f = hist_b.shape[1] // 2, hist_f.shape[1] // 2
        acc = 0.0
        for n in range(n_steps):
            pos_b, pos_f = n & (size_b - 1), n & (size_f - 1)
            for fam in range(n_fam):
                dot_lanes(taps[0][fam], hist_b[fam], (n - lags[0, fam] - kb + 1) & (size_b - 1), pads[0, fam], left)
                dot_lanes(taps[1][fam], hist_f[fam], (n - lags[1, fam] - kf + 1) & (size_f - 1), pads[1, fam], right)
                for l in range(L):
                    hist_b[fam, pos_b, l] = hist_b[fam, pos_b + size_b, l] = noise[n & 1023] + 0.5 * right[l]
                    hist_f[fam, pos_f, l] = hist_f[fam, pos_f + size_f, l] = noise[n & 1023] + 0.5 * left[l]
            dot_lanes(force_taps, hist_b[0], (n - force_lag - force_taps.size + 1) & (size_b - 1), 0, force)
            for l in range(L):
                acc += force[l]
        return acc

    return scalar, lane


def wave_cost(cell, lanes, repeats):
    """CPU ns per cell-step of the wave part, (scalar, lanes), at ``cell``'s plan's kernels."""
    ki, waves = cell.state.inputs, cell.state.waves
    lags = np.array([ki.bridge_lag, ki.finger_lag], dtype=np.int64)
    pads = np.array([ki.bridge_pad, ki.finger_pad], dtype=np.int64)
    taps = (np.ascontiguousarray(ki.bridge_taps), np.ascontiguousarray(ki.finger_taps))
    noise = np.random.default_rng(1).normal(0.0, 1e-3, 1024)
    n_steps = cell.plan.n_steps
    common = (n_steps, lags, taps, pads, int(ki.force_lag), np.ascontiguousarray(ki.force_taps))
    scalar, lane = wave_benches(lanes)
    hb, hf = np.zeros_like(waves.hist_b), np.zeros_like(waves.hist_f)
    hb_l, hf_l = np.zeros(hb.shape + (lanes,)), np.zeros(hf.shape + (lanes,))
    work = (np.zeros(lanes), np.zeros(lanes), np.zeros(lanes))
    scalar_s = cpu_best(lambda: scalar(*common, hb, hf, noise), repeats + 1)
    lane_s = cpu_best(lambda: lane(*common, hb_l, hf_l, noise, *work), repeats + 1)
    return 1e9 * scalar_s / n_steps, 1e9 * lane_s / (n_steps * lanes)


def vector_ops(dispatcher, lanes):
    """Counts of <lanes x double> arithmetic, selects and compares in the compiled LLVM IR of
    ``dispatcher`` (its callees inlined), and its calls of exp."""
    text = "\n".join(dispatcher.inspect_llvm().values())
    vec = f"<{lanes} x double>"
    counts = {op: len(re.findall(rf"= {op} (?:\w+ )*{re.escape(vec)}", text)) for op in ("fadd", "fmul", "fsub", "fdiv")}
    counts["select"] = len(re.findall(rf"= select <{lanes} x i1> [^,]+, {re.escape(vec)}", text))
    counts["fcmp"] = len(re.findall(rf"= fcmp \w+ {re.escape(vec)}", text))
    counts["exp calls"] = len(re.findall(r"call [^\n]*@(?:llvm\.exp\.\w+|exp)\(", text))
    return counts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--lanes", type=int, default=4, help="cells per batch (a compile-time constant)")
    parser.add_argument("--duration", type=float, default=1.0, help="simulated s per cell")
    parser.add_argument("--check-ir", action="store_true", help="print the vector operations of the lane solves")
    args = parser.parse_args()
    lanes, repeats = args.lanes, args.repeats
    print("load %.2f %.2f %.2f" % os.getloadavg(), f"| lanes {lanes} | repeats {repeats} | {args.duration} s cells")
    t0 = time.perf_counter()
    cells = [Cell(float(f), args.duration, repeats) for f in FORCES]
    coupled, _ = make_replays(kernel_module(cells[0].state.law))
    each_step = scalar_stepper(coupled)
    points = SETTING["hairs"]
    solvers = {name: lane_solver(lanes, points, exp)[0] for name, exp in (("libm exp", exp_libm), ("poly exp", exp_lanes))}
    if args.check_ir:
        first = cells[0]
        for name, replay in solvers.items():
            solve_group([first] * lanes, {name: replay}, coupled, each_step, 1)
            print(name, vector_ops(replay, lanes))
    top = max(float(np.max(c.inputs["speeds"])) for c in cells)
    rates = exponential_terms(cells[0].state.params.curve)[1]
    print(f"exp_lanes against np.exp, largest / mean ulp: on [-{2 * top * rates.max():.0f}, 0] (twice the largest "
          "argument of the runs) %.2f / %.3f; on [-745, 0] %.2f / %.3f"
          % (*exp_error(-2 * top * rates.max()), *exp_error(-745.0)))
    groups = [cells[k:k + lanes] for k in range(0, len(cells), lanes)]
    spread = [[cells[k] for k in SPREAD[:lanes]]] if lanes <= len(SPREAD) else []
    rows, projection = [], []
    for group in spread + groups:
        real = len(group)
        padded = group + [group[-1]] * (lanes - real)        # a partial batch runs its lanes anyway
        row, scalar_s, lane_s = solve_group(padded, solvers, coupled, each_step, repeats)
        rows.append(row)
        if group not in spread:
            projection.append((group, scalar_s[:real], lane_s))
    print("\nThe coupled solve, replayed (ns per cell-step; max relative differences against the scalar replay):")
    print_table(rows, number="{:.3g}")
    scalar_wave, lane_wave = wave_cost(cells[0], lanes, repeats)
    print(f"\nThe wave part (ns per cell-step): scalar {scalar_wave:.1f}, lanes {lane_wave:.1f}")
    print_projection(projection, scalar_wave - lane_wave)
    print(f"\n{time.perf_counter() - t0:.0f} s")


def print_projection(projection, wave_saving):
    """Per group and over the column: today's kernel CPU per cell [ms], its scalar solve and rest,
    and the projected kernel with lanes (rest - wave saving + the lane solve's share)."""
    rows, today, lanes_total = [], 0.0, {}
    for group, scalar_s, lane_s in projection:
        real, n_steps = len(group), group[0].plan.n_steps
        kernel = sum(c.kernel_s for c in group) / real
        solve = sum(scalar_s) / real
        rest = kernel - solve
        out = {"forces [N]": f"{group[0].force:.3g}-{group[-1].force:.3g}", "kernel ms/cell": 1e3 * kernel,
               "solve ms/cell": 1e3 * solve, "rest ms/cell": 1e3 * rest}
        today += kernel * real
        for name, seconds in lane_s.items():         # a padded batch's lanes cost the real cells
            projected = rest - wave_saving * n_steps * 1e-9 + seconds / real
            out[f"{name}: kernel ms/cell"] = 1e3 * projected
            out[f"{name}: ratio"] = kernel / projected
            lanes_total[name] = lanes_total.get(name, 0.0) + projected * real
        rows.append(out)
    print("\nProjection (kernel CPU per cell; rest = kernel - scalar solve; lanes: rest - wave saving + lane solve):")
    print_table(rows, number="{:.2f}")
    for name, total in lanes_total.items():
        print(f"column, {name}: today {today:.3f} s, with lanes {total:.3f} s, {today / total:.2f}x less kernel time")


if __name__ == "__main__":
    main()
