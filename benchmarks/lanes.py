"""SIMD lanes across sweep cells, measured: the 6-hair coupled friction-curve solve and the wave
part of a step, batched over L cells of one beta column, against the scalar kernel's own code.

    PYTHONPATH=src python3 benchmarks/lanes.py [--repeats N] [--lanes 4] [--duration 1.0] [--check-ir]

An experiment for issue 13 item 3: nothing of it is in the engines. Cells: cello D, beta 0.1,
6 hairs, the friction curve, Helmholtz start, the sweep's 20 forces (1 mN-2 N, log-spaced). The
cells of a column share every delay and reflection kernel (sweep/cell.py), so L of them can step
together with the lane index innermost in memory: the same wave arithmetic on L buffers, the
friction solve on L independent contact sets. About 100 s at L = 4 and 120 s at L = 8 (compiling
included) on a 2-core machine.

1. **The coupled solve.** ``lane_solver`` is engines/numba/kernel.py's ``solve_contacts`` with
   friction_rate.py's ``branch`` / ``slip_root`` / ``curve_mu`` (two exponential terms, no table:
   the friction curve) rewritten for L lanes: each phase a loop over lanes (or over the N L
   point-lanes) of straight-line arithmetic and selects (``pick``), a lane that is done or needs
   no root masked, the outer iterations and the Newton steps run while any lane needs them (the
   max over lanes), a phase or a point that no lane needs skipped. Same operations in the same
   order per lane, so with libm's exp each lane's S, forces and branches equal the scalar solve's
   bit for bit. For LLVM to pack the lanes, L and N are constants of the compiled code, every
   value lives in one flat buffer at known offsets, and the lane code compiles with Numba's SLP
   vectoriser on (``slp_vectorize``; off by default, the tree's kernels keep theirs). Replayed on
   every step's contact inputs rebuilt from a recorded run (slip_cost.contact_inputs: the
   previous step's recorded branches and sliding speeds), against the scalar solve on the same
   steps by slip_cost's own compiled replay (make_replays), called one step at a time for the
   agreement: the largest relative difference of S and of the forces over the lanes and the
   branches that differ, and a verdict (``print_agreement``: the libm lanes must be bitwise
   equal and no branch may differ, else the script stops with an error). CPU ns per cell-step, thread time, best of ``repeats``: the scalar
   replay, and the lanes (a) with np.exp (libm's, called lane by lane) and (b) with
   ``exp_lanes``, a range reduction and polynomial that vectorises (its error against np.exp is
   printed in ulp). Groups: one cell in every lane (no divergence), a group spanning the regimes,
   and the column in groups of L neighbouring forces, as a sweep would batch them (a last,
   partial group padded with its last cell). The divergence: the share of the curve evaluations
   executed that a lane needed.
2. **The wave part.** The per-step dot products of the reflection kernels (bridge and finger,
   both wave families, and the bridge force) at the plan's tap counts, and the ring-buffer writes:
   the kernel's own ``_dot`` per cell against the taps shared across lanes (``lane_dot``) on
   buffers (2P L) with the lane index innermost.
3. **The projection.** Per group of the column, per cell: the whole kernel's CPU time
   (slip_cost.recorded_run), split into the solve (the scalar replay) and the rest (at least the
   wave part: the replay costs more than the solve inside the kernel on some cells); with lanes,
   the rest less the wave saving plus the solve scaled by the lane replay's cost over the scalar
   replay's; and two bounds for perfect packing: the solve divided by the group's divergence bound
   (``divergence_bound``: every step priced at its cell's measured scalar cost of a sticking or
   a slipping step, a lane-step at its dearest lane's), and divided by L times the share of the
   curve evaluation slots the lanes used (the iterations' divergence; the real cells' share of
   a padded group). Then the column's totals.

``--check-ir`` prints the vector and scalar arithmetic in the compiled lane solves' LLVM IR.
Results: benchmarks/RESULTS.md, "Session 11: SIMD lanes across cells, measured".
"""

from __future__ import annotations

import argparse
import os
import re
import time
from contextlib import contextmanager
from functools import partial

import numba
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic
from slip_cost import (
    contact_inputs,
    cpu_best,
    kernel_module,
    make_replays,
    print_table,
    recorded_run,
)

from bowedstring.engines.numba.friction_rate import (
    MU_INF,
    N_INTERVALS,
    N_TERMS,
    NEWTON_ITERATIONS,
    TERMS,
)
from bowedstring.engines.numba.kernel import MAX_CONTACT_ITERATIONS, _dot
from bowedstring.run import build_plan

SETTING = {"string": "cello-D", "beta": 0.1, "hairs": 6, "friction": "friction-curve"}
FORCES = np.geomspace(0.001, 2.0, 20)           # the sweep's forces (sweep_bench.py, friction-curve case)
SPREAD = (0, 9, 14, 19)                         # indices of a group spanning the regimes (lanes = 4)
SAME = (0, 14, 19)                              # one cell in every lane: the lanes without divergence

# The lane buffer (lane_solver): rows of L (the solve's scalars per lane, its masks as 1.0 / 0.0),
# rows of K = N L (per point and lane: the slipping roots' scalars and masks, the counts of curve
# evaluations executed and needed), the contacts' rows of K (kernel.py's C_U ... C_SLOPE; C_TOTAL
# is held in the rows PREV, PREV2), then the branches (K).
(TOTAL, LO, HI, SWITCHES, LAST, DG_LAST, STICKING, U_STICK, SIZE, G, DG, VANISHED, WORST, EXCESS, PREV, PREV2, SUM,
 ACTIVE, ALL_STICK, SETTLED, LANDS, N_ROWS) = range(22)
Q, YF, GUESS, S, RS, RMU, RSLOPE, MU, MU1, MU2, UI, PENDING, EVAL, EXECUTED, NEEDED, N_WIDE = range(16)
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
    p = 0.0
    for j in range(len(INV_FACTORIAL) - 1, -1, -1):       # Horner, highest power first
        p = p * r + INV_FACTORIAL[j]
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
    one flat buffer (``buffer_size``; layout above), so that LLVM can tell every access apart and
    pack the lanes. The slipping roots of all N points are found together (K = N L elements per
    Newton step), where solve_contacts finds them point after point: the roots are independent
    given S, and a point after one whose root vanished keeps its old values, as there."""
    L, N = lanes, points
    K = N * L
    XB = N_ROWS * L                                 # the rows of K
    CB = XB + N_WIDE * K                            # the contacts
    SB = CB + N_CONTACT_ROWS * K                    # the branches

    @njit(error_model='numpy', inline='always')
    def w_(r, l):
        return r * L + l

    @njit(error_model='numpy', inline='always')
    def x_(r, k):
        return XB + r * K + k

    @njit(error_model='numpy', inline='always')
    def c_(r, k):
        return CB + r * K + k

    @njit(error_model='numpy', inline='always')
    def s_(k):
        return SB + k

    @njit(error_model='numpy', inline='always')
    def any_of(b, start, count):
        """Whether any of b[start:start + count] (a mask row or block) is set."""
        hit = False
        for m in range(count):
            hit |= b[start + m] != 0.0
        return hit

    @njit(error_model='numpy', inline='always')
    def curve_block(amps, rates, mu_inf, b, at, i):
        """mu, mu', mu'' of the friction curve at row ``at`` of point i's lanes into rows MU, MU1,
        MU2 (curve_mu's terms, in its order); counts the evaluations executed and those PENDING
        needed."""
        for l in range(L):
            k = i * L + l
            b[x_(MU, k)], b[x_(MU1, k)], b[x_(MU2, k)] = mu_inf, 0.0, 0.0
        for j in range(amps.size):
            a, inv_v = amps[j], rates[j]
            for l in range(L):
                k = i * L + l
                e = a * exp(-b[x_(at, k)] * inv_v)
                b[x_(MU, k)] += e
                b[x_(MU1, k)] -= e * inv_v
                b[x_(MU2, k)] += e * inv_v * inv_v
        for l in range(L):
            k = i * L + l
            b[x_(EXECUTED, k)] += 1.0
            b[x_(NEEDED, k)] += b[x_(PENDING, k)]

    @njit(error_model='numpy', inline='always')
    def guess_step(b, i):
        """slip_root's Newton step from the guess on point i's lanes (rows MU... at GUESS)."""
        for l in range(L):
            k = i * L + l
            q, yf, guess, s = b[x_(Q, k)], b[x_(YF, k)], b[x_(GUESS, k)], b[x_(S, k)]
            mu, slope, curve = b[x_(MU, k)], b[x_(MU1, k)], b[x_(MU2, k)]
            first, ev = b[x_(PENDING, k)] != 0.0, b[x_(EVAL, k)] != 0.0
            gp = 1.0 + yf * slope
            step = (guess - q + yf * mu) / gp
            landing = guess - step
            stepped = first & (gp > 0.0)
            no_root = stepped & (landing <= 0.0)
            closer = stepped & (not no_root) & (landing < s)
            done = closer & (yf * curve * step * step <= 2e-16 * gp * landing)
            s = pick(closer, landing, s)
            b[x_(S, k)] = s
            b[x_(RS, k)] = pick(done, landing, -1.0)
            b[x_(RMU, k)] = pick(done, mu - step * (slope - 0.5 * step * curve), 0.0)
            b[x_(RSLOPE, k)] = pick(done, slope - step * curve, 0.0)
            b[x_(PENDING, k)] = pick(ev & (s > 0.0) & (not (no_root | done)), 1.0, 0.0)

    @njit(error_model='numpy', inline='always')
    def descent_step(b, i):
        """One step of slip_root's descent on point i's lanes (rows MU... at S)."""
        for l in range(L):
            k = i * L + l
            q, yf, s, pending = b[x_(Q, k)], b[x_(YF, k)], b[x_(S, k)], b[x_(PENDING, k)] != 0.0
            mu, slope, curve = b[x_(MU, k)], b[x_(MU1, k)], b[x_(MU2, k)]
            rs, rmu, rslope = b[x_(RS, k)], b[x_(RMU, k)], b[x_(RSLOPE, k)]
            gp = 1.0 + yf * slope
            step = (s - q + yf * mu) / gp
            new = s - step
            moves = pending & (gp > 0.0)
            done = moves & (new > 0.0) & (yf * curve * step * step <= 2e-16 * gp * new)
            b[x_(S, k)] = pick(moves, new, s)
            b[x_(RS, k)] = pick(done, new, rs)
            b[x_(RMU, k)] = pick(done, mu - step * (slope - 0.5 * step * curve), rmu)
            b[x_(RSLOPE, k)] = pick(done, slope - step * curve, rslope)
            b[x_(PENDING, k)] = pick(moves & (new > 0.0) & (not done), 1.0, 0.0)

    @njit(error_model='numpy', inline='always')
    def slip_roots(amps, rates, mu_inf, b):
        """friction_rate.slip_root on the EVAL elements at rows Q, YF, GUESS: rows RS, RMU, RSLOPE
        (RS -1: no root). A point none of whose lanes needs a step is skipped."""
        for k in range(K):
            q, yf, guess, ev = b[x_(Q, k)], b[x_(YF, k)], b[x_(GUESS, k)], b[x_(EVAL, k)] != 0.0
            s = q - yf * mu_inf
            b[x_(S, k)], b[x_(RS, k)], b[x_(RMU, k)], b[x_(RSLOPE, k)] = s, -1.0, 0.0, 0.0
            first = ev & (s > 0.0) & (0.0 < guess) & (guess < s)     # the guess's step first
            b[x_(PENDING, k)] = pick(first, 1.0, 0.0)
            b[x_(GUESS, k)] = pick(first, guess, s)
        for i in range(N):
            if any_of(b, x_(PENDING, i * L), L):
                curve_block(amps, rates, mu_inf, b, GUESS, i)
                guess_step(b, i)
            else:
                for l in range(L):
                    k = i * L + l
                    b[x_(PENDING, k)] = pick((b[x_(EVAL, k)] != 0.0) & (b[x_(S, k)] > 0.0), 1.0, 0.0)
        for _ in range(NEWTON_ITERATIONS):      # the descent
            if not any_of(b, x_(PENDING, 0), K):
                return
            for i in range(N):
                if any_of(b, x_(PENDING, i * L), L):
                    curve_block(amps, rates, mu_inf, b, S, i)
                    descent_step(b, i)
        for i in range(N):                      # out of iterations: the curve where the descent stopped
            if any_of(b, x_(PENDING, i * L), L):
                curve_block(amps, rates, mu_inf, b, S, i)
                for l in range(L):
                    k = i * L + l
                    pending = b[x_(PENDING, k)] != 0.0
                    b[x_(RS, k)] = pick(pending, b[x_(S, k)], b[x_(RS, k)])
                    b[x_(RMU, k)] = pick(pending, b[x_(MU, k)], b[x_(RMU, k)])
                    b[x_(RSLOPE, k)] = pick(pending, b[x_(MU1, k)], b[x_(RSLOPE, k)])

    @njit(error_model='numpy', inline='always')
    def predicted(speed, at, slope, ui, state, y):
        """kernel._predicted_speed from the point's speed, C_AT and C_SLOPE."""
        guess = speed - state * (1.0 + y * slope) * (ui - at)
        return pick(speed > 0.0, guess, 0.0)

    @njit(error_model='numpy')
    def solve_lanes(amps, rates, mu_inf, y, y_t, b):
        """kernel.solve_contacts on L lanes of the buffer ``b`` (contacts U, LOAD, CAP, SPEED,
        the branches and rows PREV, PREV2 filled): S per lane into row SUM, the forces, speeds
        and branches into the buffer. Element k = i L + l is point i of lane l."""
        for l in range(L):
            b[w_(TOTAL, l)] = 2.0 * b[w_(PREV, l)] - b[w_(PREV2, l)]
            b[w_(LO, l)], b[w_(HI, l)], b[w_(SWITCHES, l)] = -np.inf, np.inf, 0.0
            b[w_(LAST, l)], b[w_(DG_LAST, l)], b[w_(ACTIVE, l)] = np.nan, np.nan, 1.0
        for _ in range(MAX_CONTACT_ITERATIONS):
            if not any_of(b, w_(ACTIVE, 0), L):
                break
            for l in range(L):
                b[w_(STICKING, l)], b[w_(U_STICK, l)] = 0.0, 0.0
                b[w_(SIZE, l)], b[w_(VANISHED, l)] = abs(b[w_(TOTAL, l)]), -1.0
            for i in range(N):
                for l in range(L):
                    k = i * L + l
                    sticks, u, total = b[s_(k)] == 0.0, b[c_(U, k)], b[w_(TOTAL, l)]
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
                b[w_(TOTAL, l)] = pick((b[w_(ACTIVE, l)] != 0.0) & all_stick, -u_stick / (y + N * y_t), total)
            slipping, vanishing = False, False
            for l in range(L):
                slipping |= (b[w_(ACTIVE, l)] != 0.0) & (b[w_(ALL_STICK, l)] == 0.0)
            if slipping:                        # a lane with a slipping point: their roots at this S
                for i in range(N):
                    for l in range(L):
                        k = i * L + l
                        st, total = b[s_(k)], b[w_(TOTAL, l)]
                        ev = (b[w_(ACTIVE, l)] != 0.0) & (b[w_(ALL_STICK, l)] == 0.0) & (st != 0.0)
                        ui = b[c_(U, k)] + y_t * total
                        b[x_(EVAL, k)] = pick(ev, 1.0, 0.0)
                        b[x_(UI, k)], b[x_(Q, k)], b[x_(YF, k)] = ui, -st * ui, y * b[c_(LOAD, k)]
                        b[x_(GUESS, k)] = predicted(b[c_(SPEED, k)], b[c_(AT, k)], b[c_(SLOPE, k)], ui, st, y)
                if any_of(b, x_(EVAL, 0), K):
                    slip_roots(amps, rates, mu_inf, b)
                    for i in range(N):              # taken in point order up to the first that vanished
                        for l in range(L):
                            k = i * L + l
                            st, load, s, mu, slope = b[s_(k)], b[c_(LOAD, k)], b[x_(RS, k)], b[x_(RMU, k)], b[
                                x_(RSLOPE, k)]
                            ev, vanished, ui = b[x_(EVAL, k)] != 0.0, b[w_(VANISHED, l)], b[x_(UI, k)]
                            g, dg, size = b[w_(G, l)], b[w_(DG, l)], b[w_(SIZE, l)]
                            force, speed, at = b[c_(FORCE, k)], b[c_(SPEED, k)], b[c_(AT, k)]
                            old_slope = b[c_(SLOPE, k)]
                            f = st * mu * load
                            d = -load * slope / (1.0 + y * load * slope)
                            ev = ev & (vanished < 0.0)
                            keep = ev & (s > 0.0)
                            b[w_(VANISHED, l)] = pick(ev & (not s > 0.0), float(i), vanished)
                            b[c_(FORCE, k)] = pick(keep, f, force)
                            b[c_(SPEED, k)] = pick(keep, s, speed)
                            b[c_(AT, k)] = pick(keep, ui, at)
                            b[c_(SLOPE, k)] = pick(keep, d, old_slope)
                            b[w_(G, l)] = pick(keep, g - f, g)
                            b[w_(DG, l)] = pick(keep, dg - y_t * d, dg)
                            b[w_(SIZE, l)] = pick(keep, size + abs(f), size)
                for l in range(L):
                    vanishing |= b[w_(VANISHED, l)] >= 0.0
            if vanishing:
                for i in range(N):                  # a vanished root: the rule's next branch
                    for l in range(L):
                        k = i * L + l
                        hit = (b[w_(ACTIVE, l)] != 0.0) & (b[w_(VANISHED, l)] == i)
                        ui = b[c_(U, k)] + y_t * b[w_(TOTAL, l)]
                        st, cap, speed = b[s_(k)], b[c_(CAP, k)], b[c_(SPEED, k)]
                        after = pick(abs(ui) <= y * cap, 0.0, pick(ui < 0.0, 1.0, -1.0))
                        b[s_(k)] = pick(hit, after, st)
                        b[c_(SPEED, k)] = pick(hit, 0.0, speed)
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
            if any_of(b, w_(LANDS, 0), L):
                for i in range(N):              # a landing Newton step: the forces to first order
                    for l in range(L):
                        k = i * L + l
                        st, total, old = b[s_(k)], b[w_(TOTAL, l)], b[w_(LAST, l)]
                        lands = (b[w_(LANDS, l)] != 0.0) & (st != 0.0)
                        speed, force, slope = b[c_(SPEED, k)], b[c_(FORCE, k)], b[c_(SLOPE, k)]
                        ui = b[c_(U, k)] + y_t * total
                        moved = predicted(speed, b[c_(AT, k)], slope, ui, st, y)
                        b[c_(SPEED, k)] = pick(lands, moved, speed)
                        b[c_(FORCE, k)] = pick(lands, force + slope * y_t * (total - old), force)
            for l in range(L):
                b[w_(WORST, l)], b[w_(EXCESS, l)] = -1.0, 0.0
            for i in range(N):                  # kernel._worst_stick
                for l in range(L):
                    k = i * L + l
                    e = abs(b[c_(U, k)] + y_t * b[w_(TOTAL, l)]) - y * b[c_(CAP, k)]
                    worst, excess = b[w_(WORST, l)], b[w_(EXCESS, l)]
                    beyond = (b[s_(k)] == 0.0) & (e > excess)
                    b[w_(WORST, l)] = pick(beyond, float(i), worst)
                    b[w_(EXCESS, l)] = pick(beyond, e, excess)
            flips = False
            for l in range(L):
                active, worst, switches = b[w_(ACTIVE, l)] != 0.0, b[w_(WORST, l)], b[w_(SWITCHES, l)]
                lo, hi, last = b[w_(LO, l)], b[w_(HI, l)], b[w_(LAST, l)]
                checked = active & (b[w_(SETTLED, l)] != 0.0) & (b[w_(VANISHED, l)] < 0.0)
                done = checked & ((worst < 0.0) | (switches > 4 * N))
                flip = checked & (not done)
                flips |= flip
                b[w_(WORST, l)] = pick(flip, worst, -1.0)
                b[w_(LO, l)] = pick(flip, -np.inf, lo)
                b[w_(HI, l)] = pick(flip, np.inf, hi)
                b[w_(LAST, l)] = pick(flip, np.nan, last)
                b[w_(SWITCHES, l)] = pick(flip, switches + 1.0, switches)
                b[w_(ACTIVE, l)] = pick(active & (not done), 1.0, 0.0)
            if flips:
                for i in range(N):
                    for l in range(L):
                        k = i * L + l
                        hit = b[w_(WORST, l)] == i
                        st, speed = b[s_(k)], b[c_(SPEED, k)]
                        after = pick(b[c_(U, k)] + y_t * b[w_(TOTAL, l)] < 0.0, 1.0, -1.0)
                        b[s_(k)] = pick(hit, after, st)
                        b[c_(SPEED, k)] = pick(hit, 0.0, speed)
        for l in range(L):
            b[w_(SUM, l)] = 0.0
        for i in range(N):
            for l in range(L):
                k = i * L + l
                sticks, force, speed = b[s_(k)] == 0.0, b[c_(FORCE, k)], b[c_(SPEED, k)]
                force = pick(sticks, -(b[c_(U, k)] + y_t * b[w_(TOTAL, l)]) / y, force)
                b[c_(FORCE, k)] = force
                b[c_(SPEED, k)] = pick(sticks, 0.0, speed)
                b[w_(SUM, l)] += force

    @njit(error_model='numpy')
    def replay(amps, rates, mu_inf, y, y_t, steps, u, loads, caps, before, speeds, totals, b, s_out, f_out, st_out):
        """solve_lanes on the recorded inputs of ``steps`` (arrays (n, K), element i L + l point i
        of lane l; totals (n, L); the branches and speeds of the step before, as slip_cost's
        coupled replay): S, forces and branches per step into s_out, f_out, st_out ((n_steps, L),
        (n_steps, K))."""
        acc = 0.0
        width = u.shape[1]                      # K, but not a constant: the copies then vectorise
        for n in steps:                         # (checked for overlap at run time) instead of unrolling
            for k in range(width):
                b[c_(U, k)], b[c_(LOAD, k)], b[c_(CAP, k)] = u[n, k], loads[n, k], caps[n, k]
                b[c_(SPEED, k)], b[s_(k)] = speeds[n - 1, k], before[n - 1, k]
            for l in range(L):
                b[w_(PREV, l)], b[w_(PREV2, l)] = totals[n - 1, l], totals[n - 2, l]
            solve_lanes(amps, rates, mu_inf, y, y_t, b)
            for l in range(L):
                s_out[n, l] = b[w_(SUM, l)]
                acc += b[w_(SUM, l)]
            for k in range(width):
                f_out[n, k], st_out[n, k] = b[c_(FORCE, k)], b[s_(k)]
        return acc

    return replay, solve_lanes


def buffer_size(lanes, points):
    """Length of lane_solver's buffer."""
    return N_ROWS * lanes + (N_WIDE + N_CONTACT_ROWS + 1) * points * lanes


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
        self.slips = ~((st[2:] == 0).all(axis=1) & (st[1:-1] == 0).all(axis=1))    # per step of ``steps``
        self.slipping = float(np.mean(self.slips))
        self.steps = np.arange(2, st.shape[0])
        self.step_s = None          # CPU s of the scalar solve per sticking and per slipping step

    def step_costs(self, coupled, repeats):
        """(sticking, slipping) CPU s per step of the scalar replay on this cell's steps of each
        kind (slip_cost's split: a step is sticking where every point sticks before and after)."""
        if self.step_s is None:
            c, params = self.inputs, self.state.params
            costs = []
            for chosen in (self.steps[~self.slips], self.steps[self.slips]):
                if chosen.size == 0:
                    costs.append(0.0)
                    continue
                call = partial(coupled, params, c["y"], c["y_t"], chosen, c["u"], c["loads"], c["caps"],
                               c["states"], c["speeds"], c["totals"], c["states"][0].copy(),
                               np.zeros_like(self.state.waves.contacts))
                call()
                costs.append(cpu_best(call, repeats) / chosen.size)
            self.step_s = tuple(costs)
        return self.step_s


def divergence_bound(lanes, cells, coupled, repeats):
    """How much faster than the scalar solve on ``cells`` the group ``lanes`` could step them at
    the very best: the scalar cost of the cells' steps (each priced at its cell's measured cost
    per sticking or slipping step) over the cost of the group's steps priced at the dearest
    lane's (perfect packing, no overhead: a lane-step takes as long as its slowest lane). At most
    L for L cells; lower the more the lanes diverge."""
    def priced(cell):
        sticking, slipping = cell.step_costs(coupled, repeats)
        return np.where(cell.slips, slipping, sticking)

    return sum(float(np.sum(priced(c))) for c in cells) / float(np.sum(np.max([priced(c) for c in lanes], axis=0)))


def lane_stack(cells, key):
    """The cells' ``key`` input with the lane index innermost: (n, N L) (element i L + l: point i
    of lane l) or (n, L)."""
    stacked = np.stack([c.inputs[key] for c in cells], axis=-1).astype(np.float64)
    return np.ascontiguousarray(stacked.reshape(stacked.shape[0], -1))


def solve_group(cells, solvers, coupled, each_step, repeats):
    """Agreement and CPU time of the lane solves against the scalar replay on the cells of one
    group (module docstring, item 1): (a dict of figures, the scalar replay's CPU s per cell,
    each lane solve's CPU s, the lowest share of its curve evaluations that a lane needed)."""
    first = cells[0]
    params, y, y_t, steps = first.state.params, first.inputs["y"], first.inputs["y_t"], first.steps
    n_steps, n_pts, lanes = first.inputs["u"].shape[0], first.inputs["u"].shape[1], len(cells)
    contacts0 = np.zeros_like(first.state.waves.contacts)
    force_row = kernel_module(first.state.law).C_FORCE
    scalar_s, reference, lane_s, used = [], [], {}, {}
    for cell in cells:
        c = cell.inputs
        args = (params, y, y_t, steps, c["u"], c["loads"], c["caps"], c["states"], c["speeds"], c["totals"])
        s_ref, f_ref, st_ref = np.zeros(n_steps), np.zeros((n_steps, n_pts)), np.zeros((n_steps, n_pts))
        each_step(*args, c["states"][0].copy(), contacts0.copy(), force_row, s_ref, f_ref, st_ref)
        reference.append((s_ref, f_ref, st_ref))
        scalar_s.append(cpu_best(partial(coupled, *args, c["states"][0].copy(), contacts0.copy()), repeats))
    u, loads, caps = lane_stack(cells, "u"), lane_stack(cells, "loads"), lane_stack(cells, "caps")
    before, speeds, totals = lane_stack(cells, "states"), lane_stack(cells, "speeds"), lane_stack(cells, "totals")
    amps, rates, mu_inf = exponential_terms(params.curve)
    row = {"forces [N]": ", ".join(f"{c.force:.3g}" for c in cells),
           "slipping steps": ", ".join(f"{100 * c.slipping:.0f}%" for c in cells),
           "scalar ns/cell-step": 1e9 * sum(scalar_s) / (steps.size * lanes)}
    for name, replay in solvers.items():
        buffer = np.zeros(buffer_size(lanes, n_pts))
        outs = (np.zeros((n_steps, lanes)), np.zeros((n_steps, n_pts * lanes)), np.zeros((n_steps, n_pts * lanes)))
        args = (amps, rates, mu_inf, y, y_t, steps, u, loads, caps, before, speeds, totals, buffer)
        with slp_vectorize():
            replay(*args, *outs)
        forces, states = (a.reshape(n_steps, n_pts, lanes) for a in outs[1:])
        s_diff, f_diff, branches = 0.0, 0.0, 0
        for lane, (s_ref, f_ref, st_ref) in enumerate(reference):
            s_diff = max(s_diff, relative(outs[0][steps, lane], s_ref[steps]))
            f_diff = max(f_diff, relative(forces[steps, :, lane], f_ref[steps]))
            branches += int(np.sum(states[steps, :, lane] != st_ref[steps]))
        wide = buffer[N_ROWS * lanes:].reshape(-1, n_pts * lanes)
        executed, needed = wide[EXECUTED].sum(), wide[NEEDED].sum()
        row[f"{name}: max rel. diff S"], row[f"{name}: forces"] = s_diff, f_diff
        row[f"{name}: branches differing"] = branches
        used[name] = needed / max(executed, 1.0)
        row[f"{name}: curve lanes used"] = f"{100 * used[name]:.0f}%"
        lane_s[name] = cpu_best(partial(replay, *args, *outs), repeats)
        row[f"{name} ns/cell-step"] = 1e9 * lane_s[name] / (steps.size * lanes)
    row["divergence bound"] = divergence_bound(cells, cells, coupled, repeats)
    return row, scalar_s, lane_s, min(used.values())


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


def lane_dot(lanes):
    """A compiled out[l] = sum_{j >= first} taps[j] buf[(start + j) L + l] for l < L: the taps
    shared by the lanes, one accumulator per lane held in a local (written out from generated
    source, one name per lane, so that the SLP vectoriser packs them; accumulators in an array
    would be stored and reloaded at every tap)."""
    names = [f"a{l}" for l in range(lanes)]
    source = "\n".join([
        "def dot_lanes(taps, buf, start, first, out):",
        "    t = taps[first:]",
        f"    b = buf[(start + first) * {lanes}:(start + taps.size) * {lanes}]",
        f"    {', '.join(names)} = {', '.join(['0.0'] * lanes)}",
        "    for j in range(t.size):",
        "        tj = t[j]",
        *(f"        {a} += tj * b[j * {lanes} + {l}]" for l, a in enumerate(names)),
        *(f"    out[{l}] = {a}" for l, a in enumerate(names))])
    space = {}
    exec(source, space)                 # noqa: S102 (our own generated text)
    return njit(error_model='numpy', fastmath=True, inline='always')(space["dot_lanes"])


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

    dot_lanes = lane_dot(L)

    @njit(error_model='numpy')
    def lane(n_steps, lags, taps, pads, force_lag, force_taps, hist_b, hist_f, noise, left, right, force):
        """scalar's work on L cells at once, buffers (F, 2P L) with the lane index innermost."""
        n_fam, kb, kf = lags.shape[1], taps[0].shape[1], taps[1].shape[1]
        size_b, size_f = hist_b.shape[1] // (2 * L), hist_f.shape[1] // (2 * L)
        acc = 0.0
        for n in range(n_steps):
            pos_b, pos_f = (n & (size_b - 1)) * L, (n & (size_f - 1)) * L
            for fam in range(n_fam):
                dot_lanes(taps[0][fam], hist_b[fam], (n - lags[0, fam] - kb + 1) & (size_b - 1), pads[0, fam], left)
                dot_lanes(taps[1][fam], hist_f[fam], (n - lags[1, fam] - kf + 1) & (size_f - 1), pads[1, fam], right)
                for l in range(L):
                    hist_b[fam, pos_b + l] = hist_b[fam, pos_b + size_b * L + l] = noise[n & 1023] + 0.5 * right[l]
                    hist_f[fam, pos_f + l] = hist_f[fam, pos_f + size_f * L + l] = noise[n & 1023] + 0.5 * left[l]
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
    hb_l, hf_l = np.zeros((hb.shape[0], hb.shape[1] * lanes)), np.zeros((hf.shape[0], hf.shape[1] * lanes))
    work = (np.zeros(lanes), np.zeros(lanes), np.zeros(lanes))
    scalar_s = cpu_best(lambda: scalar(*common, hb, hf, noise), repeats + 1)
    with slp_vectorize():
        lane(*common, hb_l, hf_l, noise, *work)
    lane_s = cpu_best(lambda: lane(*common, hb_l, hf_l, noise, *work), repeats)
    return 1e9 * scalar_s / n_steps, 1e9 * lane_s / (n_steps * lanes)


def vector_ops(dispatcher):
    """Counts of the vector arithmetic (<n x double>, any n > 1: AVX2 packs 4) and of the
    scalar arithmetic in the optimised LLVM IR of ``dispatcher`` (its callees inlined), and its
    calls of exp (libm's, scalar, when the lanes call np.exp)."""
    text = "\n".join(dispatcher.inspect_llvm().values())
    ops = "fadd|fmul|fsub|fdiv|fcmp \\w+"
    vector = re.findall(rf"= (?:{ops}) (?:\w+ )*<(\d+) x double>", text)
    return {"vector ops": len(vector), "widths": sorted({int(n) for n in vector}),
            "scalar ops": len(re.findall(rf"= (?:{ops}) (?:\w+ )*double ", text)),
            "vector selects": len(re.findall(r"= select <\d+ x i1>", text)),
            "exp calls": len(re.findall(r"call [^\n]*@(?:llvm\.exp\.\w+|exp)\(", text))}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--lanes", type=int, default=4, help="cells per batch (a compile-time constant)")
    parser.add_argument("--duration", type=float, default=1.0, help="simulated s per cell")
    parser.add_argument("--check-ir", action="store_true", help="print the vector operations of the lane solves")
    args = parser.parse_args()
    lanes, repeats = args.lanes, args.repeats
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"load {load} | lanes {lanes} | repeats {repeats} | {args.duration} s cells")
    t0 = time.perf_counter()
    cells = [Cell(float(f), args.duration, repeats) for f in FORCES]
    coupled, _ = make_replays(kernel_module(cells[0].state.law))
    each_step = scalar_stepper(coupled)
    points = SETTING["hairs"]
    solvers = {name: lane_solver(lanes, points, exp)[0]
               for name, exp in (("libm exp", exp_libm), ("poly exp", exp_lanes))}
    if args.check_ir:
        first = cells[0]
        for name, replay in solvers.items():
            solve_group([first] * lanes, {name: replay}, coupled, each_step, 1)
            print(name, vector_ops(replay))
    top = max(float(np.max(c.inputs["speeds"])) for c in cells)
    rates = exponential_terms(cells[0].state.params.curve)[1]
    print(f"exp_lanes against np.exp, largest / mean ulp: on [-{2 * top * rates.max():.0f}, 0] (twice the largest "
          "argument of the runs) %.2f / %.3f; on [-745, 0] %.2f / %.3f"
          % (*exp_error(-2 * top * rates.max()), *exp_error(-745.0)))
    groups = [cells[k:k + lanes] for k in range(0, len(cells), lanes)]
    spread = [[cells[k] for k in SPREAD[:lanes]]] if lanes <= len(SPREAD) else []
    same = [[cells[k]] * lanes for k in SAME]
    rows, projection = [], []
    for group in same + spread + groups:
        real = len(group)
        padded = group + [group[-1]] * (lanes - real)        # a partial batch runs its lanes anyway
        row, scalar_s, lane_s, used = solve_group(padded, solvers, coupled, each_step, repeats)
        rows.append(row)
        if group in groups:
            bounds = (divergence_bound(padded, group, coupled, repeats), used * real)    # L used, the real share
            projection.append((group, scalar_s[:real], lane_s, bounds))
    print("\nThe coupled solve, replayed (ns per cell-step; max relative differences against the scalar replay):")
    print_table(rows, number="{:.3g}")
    print_agreement(rows, solvers)
    scalar_wave, lane_wave = wave_cost(cells[0], lanes, repeats)
    print(f"\nThe wave part (ns per cell-step): scalar {scalar_wave:.1f}, lanes {lane_wave:.1f}")
    print_projection(projection, scalar_wave, lane_wave)
    print(f"\n{time.perf_counter() - t0:.0f} s")


def print_agreement(rows, solvers):
    """Say whether each lane solve agreed with the scalar solve on every step of every group:
    bitwise for libm's exp (else the experiment measures nothing: exit with an error), to the
    largest relative differences printed for exp_lanes; no branch may differ."""
    for name in solvers:
        s_diff = max(row[f"{name}: max rel. diff S"] for row in rows)
        f_diff = max(row[f"{name}: forces"] for row in rows)
        branches = sum(row[f"{name}: branches differing"] for row in rows)
        print(f"agreement, {name}: S to {s_diff:.2g}, forces to {f_diff:.2g} relative, {branches} branches differ"
              + (" (bitwise)" if s_diff == f_diff == branches == 0 else ""))
        if branches or (name == "libm exp" and s_diff + f_diff > 0.0):
            raise SystemExit(f"the {name} lanes disagree with the scalar solve: nothing measured")


def print_projection(projection, wave_scalar, wave_lanes):
    """Per group and over the column: today's kernel CPU per cell [ms] and its split, the solve
    (the scalar replay; where that leaves less than the wave part for the rest, the rest is taken
    as the wave part: the replay costs more than the solve inside the kernel) and the rest; the
    kernel with lanes: the rest less the wave saving (none where the lane layout is slower: the
    scalar dots would stay) plus the solve times the lane replay's cost over the scalar replay's;
    and two bounds of what perfect packing could do: the solve divided by the group's
    divergence_bound (divergence between sticking and slipping steps), and by the real cells'
    share of L times the curve evaluation slots used (divergence in the iterations, at the
    prototype's packing by point)."""
    rows, today, totals = [], 0.0, {}
    for group, scalar_s, lane_s, (steps_bound, slots_bound) in projection:
        real, n_steps = len(group), group[0].plan.n_steps
        kernel = sum(c.kernel_s for c in group) / real
        replayed = sum(scalar_s) / real
        rest = max(kernel - replayed, 1e-9 * wave_scalar * n_steps)
        solve = kernel - rest
        out = {"forces [N]": f"{group[0].force:.3g}-{group[-1].force:.3g}", "kernel ms/cell": 1e3 * kernel,
               "solve ms/cell": 1e3 * solve, "rest ms/cell": 1e3 * rest}
        today += kernel * real
        kept = rest - 1e-9 * max(wave_scalar - wave_lanes, 0.0) * n_steps
        projected = {name: kept + solve * (seconds / real) / replayed     # a padded batch's lanes: the real cells'
                     for name, seconds in lane_s.items()}
        projected["divergence bound"] = kept + solve / steps_bound
        projected["slot bound"] = kept + solve / slots_bound
        for label, value in projected.items():
            out[f"{label}: ms/cell"], out[f"{label}: ratio"] = 1e3 * value, kernel / value
            totals[label] = totals.get(label, 0.0) + value * real
        rows.append(out)
    print("\nProjection (kernel CPU per cell, today and with lanes; module docstring, item 3):")
    print_table(rows, number="{:.2f}")
    for label, total in totals.items():
        print(f"column, {label}: today {today:.3f} s, with lanes {total:.3f} s: {today / total:.2f}x less kernel time")


if __name__ == "__main__":
    main()
