"""The compiled time loop (Numba), specialised on a friction law (laws.py, specialise.py).

Scheme (McIntyre, Schumacher & Woodhouse 1983; Euphonics 9.7.1): at each contact point i the
string velocity is v_i = v_h,i + Y f_i, with v_h the sum of the waves arriving from both sides
(every wave family: transverse, torsional) and Y = sum 1 / (2 Z) the point admittance. The time
step is the transverse travel time between neighbouring points or a whole fraction of it
(plan.py), so within a step each point's transverse waves carry only its own force: one scalar
friction solve per point. With torsion on a bow of several points, the torsional motion under
the bow is shared by all the points within the step and they are solved together
(_coupled_step, solve_contacts: v = v_h + A f, A = Y I + Y_t 1 1^T; docs/model.md). Waves
leaving the outermost points return through the reflection kernels (reflection.py), read from
doubled ring buffers so that every convolution is one contiguous dot product; waves crossing a
gap come from per-point ring buffers through the gap's two taps. Nothing is allocated inside the time loop.

Speed: nothing here allocates, so every function is compiled without reference counting
(``_nrt=False``), which otherwise increfs and decrefs each array argument of every call (atomic
operations: about half the time of a thermal run). The friction law's functions are inlined into
simulate (inline='always'), except those kept out of line for fastmath (_dot here, the thermal
laws' heat_steps). error_model='numpy' drops the division-by-zero checks and their exits (every
divisor is positive where it is used).

State codes: 0 stick, 1 slip (string slower than the bow), -1 reverse slip (string faster).

The friction law: the functions imported on the line marked ``# LAW`` (law.CompiledLaw; load,
branch and settle only for the coupled solve), and whether it has the coupled hooks (``COUPLED``,
the line marked ``# LAW COUPLED``: a constant, so the solve is chosen when the loop compiles).
This file, as it stands, runs the rate-curve laws; specialise.py writes a copy of it with those
lines importing another law's functions and its flag, so that each law gets its own compiled and
cached loop with its functions inlined, and no law is known here.

Gestures (motion.py): the bow force and speed are per-step arrays; a tilt that changes gives each
point the share (1 + s[n] lin_i) / N of the force, s the weight slope (_point_share). A moving bow
(plan.Travel; docs/model.md, "A moving bow") adds two variable fractional delays
(_read_between): the wave towards the bridge passes one into ``at_bridge`` (the bridge kernel's
input), the wave towards the finger one into ``at_finger`` (the finger kernel's input); the
bridge force is a third such read, of the wave leaving the bridge-side point, at the one-way
delay to the bridge. A still bow skips them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from bowedstring.engines.numba.friction_rate import branch, contact, end_step, load, probe, settle  # LAW
COUPLED = True  # LAW COUPLED


@njit(cache=True, fastmath=True, error_model='numpy', _nrt=False)
def _dot(taps, buf, start, first):
    """sum_j taps[j] buf[start + j] over j >= first (the taps before ``first`` are padding).
    Kept out of line so that fastmath lets the sum vectorise; slices drop the index checks."""
    t = taps[first:]
    b = buf[start + first: start + taps.size]
    acc = 0.0
    for j in range(t.size):
        acc += t[j] * b[j]
    return acc


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def _read_between(ring, size, n, delay):
    """x[n - delay] for a fractional ``delay`` >= 1 [samples] from a doubled ring buffer of period
    ``size`` (a power of two) that holds x up to step n: reflection.delay_kernel's four taps, the
    linear interpolation smoothed by (e, 1 - 2e, e), e = (1/4 - f (1 - f)) / 2, all >= 0 (no
    overshoot) with variance 1/4 at every fraction f (no click as the delay moves across the grid)."""
    whole = int(delay)
    f = delay - whole
    e = 0.5 * (0.25 - f * (1.0 - f))
    g = 1.0 - 2.0 * e
    p = (n - whole - 2) & (size - 1)            # the oldest of x[n - whole + 1 - k], k = 0..3
    return (e * f * ring[p] + (g * f + e * (1.0 - f)) * ring[p + 1]
            + (e * f + g * (1.0 - f)) * ring[p + 2] + e * (1.0 - f) * ring[p + 3])


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def _point_share(share, tilt_bow, tilt_share, n, i):
    """Point i's fraction of the bow force at step n: its fixed share, or with a changing tilt
    (tilt_bow not empty) share_i + s[n] tilt_share_i (share then flat 1 / N, tilt_share lin_i / N)."""
    if tilt_bow.size == 0:
        return share[i]
    return share[i] + tilt_bow[n] * tilt_share[i]


# ``contacts`` rows (plan.Buffers.contacts, (plan.CONTACT_ROWS, N)): per point u = v_h - v_bow [m/s]
# before the torsional reaction, the load Fn [N] (normal force, times kappa m(T) for a thermal
# law), the largest sticking force [N], the friction force [N], the sliding speed [m/s] (also the
# next solve's warm start); C_TOTAL keeps the sums of the forces of the last step
# (column 0) and of the step before (column 1); C_AT the u + y_t S [m/s] at which the sliding
# speed was found and C_SLOPE df/du there (the first-order predictions of _predicted_speed and
# solve_contacts's last step); C_NORMAL the normal force [N].
C_U, C_LOAD, C_CAP, C_FORCE, C_SPEED, C_TOTAL, C_AT, C_SLOPE, C_NORMAL = range(9)
MAX_CONTACT_ITERATIONS = 60


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def _worst_stick(y, y_t, total, state, contacts):
    """The sticking point furthest beyond its limit |u_i + y_t S| <= y cap_i, or -1 if none is."""
    worst, excess = -1, 0.0
    for i in range(state.size):
        if state[i] == 0:
            e = abs(contacts[C_U, i] + y_t * total) - y * contacts[C_CAP, i]
            if e > excess:
                worst, excess = i, e
    return worst


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def _predicted_speed(contacts, i, ui, state, y):
    """Point i's warm start for its slipping root at ``ui`` = u_i + y_t S on branch ``state``: the
    last sliding speed s found (at C_AT) moved to ``ui`` along the branch, s = -state (u + y f),
    ds/du = -state (1 + y df/du), df/du in C_SLOPE; any guess is safe (friction_rate.slip_root),
    a close one saves curve evaluations. 0 (none) when the point was not slipping."""
    speed = contacts[C_SPEED, i]
    if speed <= 0.0:
        return 0.0
    return speed - state * (1.0 + y * contacts[C_SLOPE, i]) * (ui - contacts[C_AT, i])


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def _newton_lands(total, dg, last, dg_last, step, size):
    """Whether solve_contacts's Newton step ``step`` from ``total`` (g' = ``dg`` > 0 there) leaves
    |g| below a tenth of its tolerance, 1e-15 ``size``, so that the forces at the landing point
    may be taken to first order without evaluating the law again: the error of the step is
    g'' step^2 / 2, g'' the secant of g' from the last evaluation on the same branches (``last``,
    g' ``dg_last``; NaN: none, then False). Only after a step that converged (|step| at most
    |total - last| / 100), so that the secant is of the neighbourhood."""
    if not abs(step) <= 0.01 * abs(total - last):
        return False
    return abs((dg - dg_last) / (total - last)) * step * step <= 2e-15 * size


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def solve_contacts(law, y, y_t, state, contacts):
    """The friction forces of all N points at once when they share a torsional motion (the
    torsional line under the bow taken as rigid within a step; docs/model.md, "Torsion between
    contacts"): point i moves at v_i - v_bow = u_i + y f_i + y_t S, S = sum_j f_j, i.e.
    v = v_h + A f with A = y I + y_t 1 1^T. For given branches (stick or slip per point) each f_i is
    a function of S alone, so S solves the scalar equation g(S) = S - sum_i f_i(u_i + y_t S) = 0.
    The sticking points' part is linear (f_i = -(u_i + y_t S) / y), so with none slipping S is
    closed-form; else Newton's method from the last two steps' S extrapolated, g' = 1 + n_stick
    y_t / y - y_t sum_slip df_i/du (bisection inside the bracket of the signs seen when g' <= 0 or
    a step leaves it) until |g| <= 1e-14 (|S| + sum |f_i|), or until a converged step's own error
    is a tenth of that (_newton_lands: the forces at its landing point then to first order, one
    evaluation of the law fewer); each slipping point's root starts from its last one moved along
    its branch to the new S (_predicted_speed). Branches start at the previous
    states and follow the hysteresis rule of McIntyre, Schumacher & Woodhouse (1983), applied to
    the whole bow: a slipping point whose root vanishes sticks if it can, else slips the other
    way; once the forces agree, the sticking point furthest beyond its limit slips (in the
    direction its load line dictates) and the solve goes on. The law enters through its
    ``branch`` (law.CompiledLaw). ``contacts`` rows C_U, C_LOAD, C_CAP
    filled by the caller; returns S and leaves f and speeds in its rows, the branches in
    ``state``."""
    n_pts = state.size
    total = 2.0 * contacts[C_TOTAL, 0] - contacts[C_TOTAL, 1]      # the last two steps' S, extrapolated
    lo, hi = -np.inf, np.inf
    switches = 0
    last, dg_last = np.nan, np.nan                      # the last evaluation on these branches (none: NaN)
    for _ in range(MAX_CONTACT_ITERATIONS):
        sticking, u_stick, size = 0, 0.0, abs(total)
        for i in range(n_pts):
            if state[i] == 0:
                sticking += 1
                u_stick += contacts[C_U, i]
                size += abs(contacts[C_U, i] + y_t * total) / y
        settled = sticking == n_pts
        if settled:                                     # all stick: linear
            total = -u_stick / (y + n_pts * y_t)
        else:
            g = total * (1.0 + sticking * y_t / y) + u_stick / y
            dg = 1.0 + sticking * y_t / y
            vanished = -1
            for i in range(n_pts):
                if state[i] != 0:
                    ui = contacts[C_U, i] + y_t * total
                    f, d, sp, ok = branch(law, ui, y, contacts[C_LOAD, i], state[i],
                                          _predicted_speed(contacts, i, ui, state[i], y))
                    if not ok:
                        vanished = i
                        break
                    contacts[C_FORCE, i], contacts[C_SPEED, i] = f, sp
                    contacts[C_AT, i], contacts[C_SLOPE, i] = ui, d
                    g -= f
                    dg -= y_t * d
                    size += abs(f)
            if vanished >= 0:                           # a slipping root vanished: the rule's next branch
                ui = contacts[C_U, vanished] + y_t * total
                state[vanished] = 0 if abs(ui) <= y * contacts[C_CAP, vanished] else (1 if ui < 0.0 else -1)
                contacts[C_SPEED, vanished] = 0.0
                lo, hi = -np.inf, np.inf
                last = np.nan
                switches += 1
                continue
            settled = abs(g) <= 1e-14 * size
            if not settled:
                if g < 0.0:
                    lo = total
                else:
                    hi = total
                new = total - g / dg if dg > 0.0 else total - g
                if not lo < new < hi:
                    new = 0.5 * (lo + hi) if lo > -np.inf and hi < np.inf else total - g
                elif dg > 0.0 and _newton_lands(total, dg, last, dg_last, new - total, size):
                    for i in range(n_pts):              # the forces at the landing point, to first order
                        if state[i] != 0:
                            ui = contacts[C_U, i] + y_t * new
                            contacts[C_SPEED, i] = _predicted_speed(contacts, i, ui, state[i], y)
                            contacts[C_FORCE, i] += contacts[C_SLOPE, i] * y_t * (new - total)
                    settled = True
                last, dg_last = total, dg
                total = new
        if settled:
            worst = _worst_stick(y, y_t, total, state, contacts)
            if worst < 0 or switches > 4 * n_pts:
                break
            state[worst] = 1 if contacts[C_U, worst] + y_t * total < 0.0 else -1
            contacts[C_SPEED, worst] = 0.0
            lo, hi = -np.inf, np.inf
            last = np.nan
            switches += 1
    forces = 0.0
    for i in range(n_pts):
        if state[i] == 0:
            contacts[C_FORCE, i] = -(contacts[C_U, i] + y_t * total) / y
            contacts[C_SPEED, i] = 0.0
        forces += contacts[C_FORCE, i]
    return forces


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def _contact_sum(law, y, y_t, total, state, fstate, contacts):
    """(sum_i f_i, sum_i |f_i|) with each point's ``contact`` at u_i + y_t S, S = ``total``, from its
    previous state (_contact_solve)."""
    forces, size = 0.0, 0.0
    for i in range(state.size):
        f, _ = contact(law, contacts[C_U, i] + y_t * total, y, contacts[C_LOAD, i], state[i], fstate, i)
        forces += f
        size += abs(f)
    return forces, size


@njit(cache=True, error_model='numpy', _nrt=False)
def _contact_solve(law, y, y_t, state, fstate, contacts):
    """solve_contacts for a law without the coupled hooks (law.CompiledLaw): S solves
    g(S) = S - sum_i f_i(u_i + y_t S) = 0 with f_i the law's own ``contact`` at point i from its
    previous state (so the hysteresis rule is the law's, point by point), by secant steps from the
    last two steps' S extrapolated, kept inside the bracket of the signs seen (bisection when a
    step leaves it), until |g| <= 1e-14 (|S| + sum |f_i|) or the bracket closes to rounding (a law
    whose g jumps over 0). Then each point's contact at the root sets its force and state. Slower
    than solve_contacts (the law's whole contact per evaluation); ``contacts`` rows C_U and C_LOAD
    (the normal force) filled by the caller; returns S."""
    total = 2.0 * contacts[C_TOTAL, 0] - contacts[C_TOTAL, 1]
    lo, hi = -np.inf, np.inf
    last, g_last = 0.0, 0.0
    for k in range(MAX_CONTACT_ITERATIONS):
        forces, size = _contact_sum(law, y, y_t, total, state, fstate, contacts)
        g = total - forces
        if abs(g) <= 1e-14 * (abs(total) + size):
            break
        if g < 0.0:
            lo = total
        else:
            hi = total
        bracketed = lo > -np.inf and hi < np.inf
        if bracketed and hi - lo <= 1e-15 * max(abs(lo), abs(hi)):
            break
        new = total - g                             # g' >= 1 where every point sticks or slips at a fixed force
        if k > 0 and g != g_last:
            new = total - g * (total - last) / (g - g_last)
        if not lo < new < hi:
            new = 0.5 * (lo + hi) if bracketed else total - g
        last, g_last, total = total, g, new
    forces = 0.0
    for i in range(state.size):
        f, st = contact(law, contacts[C_U, i] + y_t * total, y, contacts[C_LOAD, i], state[i], fstate, i)
        contacts[C_FORCE, i] = f
        state[i] = st
        forces += f
    return forces


@njit(cache=True, error_model='numpy', _nrt=False, inline='always')
def _coupled_step(n, v_bow, f_bow, share, tilt_bow, tilt_share, adm, slot, to_finger, to_bridge, from_left, from_right,
                  law, state, fstate, contacts, record, r, vel_out, force_out, state_out, temp_out, keep_temperature):
    """Step n of the points of a bow with torsion (_loop's G < F): the transverse waves arrive at
    each point (family 0), the torsional ones at the bow from both ends (family 1, from_left[1, 0]
    and from_right[1, N - 1]); the law's ``load`` gives each point's load and sticking limit at
    its normal force (_point_share), solve_contacts the forces (_contact_solve for a law without
    the coupled hooks), the law's ``settle`` takes each point's result; the transverse waves leave each point, the torsional ones leave the bow both
    ways carrying y_t S."""
    n_pts = state.size
    y, y_t = adm[0], adm[1]
    w_in = from_left[1, 0] + from_right[1, n_pts - 1]       # torsional velocity before the reaction
    for i in range(n_pts):
        if record and keep_temperature:
            temp_out[r, i] = probe(law, fstate, i)
        normal = f_bow[n] * _point_share(share, tilt_bow, tilt_share, n, i)
        contacts[C_NORMAL, i] = normal
        contacts[C_U, i] = from_left[0, i] + from_right[0, i] + w_in - v_bow[n]
        contacts[C_LOAD, i], contacts[C_CAP, i] = load(law, fstate, i, normal)
    if COUPLED:                                     # the law's CompiledLaw.coupled, fixed by specialise.py
        total = solve_contacts(law, y, y_t, state, contacts)
    else:
        total = _contact_solve(law, y, y_t, state, fstate, contacts)
    contacts[C_TOTAL, 1] = contacts[C_TOTAL, 0]
    contacts[C_TOTAL, 0] = total
    for i in range(n_pts):
        f = contacts[C_FORCE, i]
        to_finger[0, i, slot] = from_left[0, i] + f * y
        to_bridge[0, i, slot] = from_right[0, i] + f * y
        if record:
            vel_out[r, i] = contacts[C_U, i] + v_bow[n] + y * f + y_t * total
            force_out[r, i] = f
            state_out[r, i] = state[i]
        settle(law, fstate, i, f, state[i], contacts[C_SPEED, i], contacts[C_NORMAL, i], contacts[C_LOAD, i])
    to_finger[1, n_pts - 1, slot] = from_left[1, 0] + y_t * total
    to_bridge[1, 0, slot] = from_right[1, n_pts - 1] + y_t * total


@njit(cache=True, error_model='numpy', _nrt=False, nogil=True)     # nogil: sweeps run cells on threads (sweep/execute.py)
def simulate(inputs, waves, law, fstate, out):
    """Run the time loop in place. ``inputs``: inputs.KernelInputs (the plan; shapes there);
    ``waves``: plan.Buffers, whose hist_b, hist_f (F, 2P) are doubled ring buffers of the waves
    leaving the end points, holding the past (n < 0), to_finger, to_bridge (F, N, G) ring buffers
    (slot n mod G, G a power of two > lag + 1) of the waves that left each point, from_left,
    from_right (F, N) scratch for the waves arriving at each point, state (N,) int8; ``law`` the
    friction law's parameters and ``fstate`` (N, S) its state per point (law.CompiledLaw); ``out``:
    inputs.KernelOutputs, the bridge force (n_steps,) and the per-point rows (n_rec, N) written
    every ``every`` steps (``every`` 0: bridge force only; temperature (0, N) unless the law has
    one). Temperatures recorded are those the step's friction used (the law's ``probe``). A moving
    bow (inputs.travel_extras not empty) reads through waves.at_bridge and waves.at_finger (module
    docstring); a changing tilt (inputs.tilt_bow not empty) sets each point's share per step."""
    v_bow, f_bow, share, adm, z0 = inputs.v_bow, inputs.f_bow, inputs.share, inputs.adm, inputs.z0
    bridge_lag, bridge_taps, bridge_pad = inputs.bridge_lag, inputs.bridge_taps, inputs.bridge_pad
    finger_lag, finger_taps, finger_pad = inputs.finger_lag, inputs.finger_taps, inputs.finger_pad
    force_lag, force_taps, gap_lag, gap_taps = inputs.force_lag, inputs.force_taps, inputs.gap_lag, inputs.gap_taps
    every = inputs.every
    extras, travel, inv_ratio, span = inputs.travel_extras, inputs.travel, inputs.inv_ratio, inputs.span
    tilt_bow, tilt_share = inputs.tilt_bow, inputs.tilt_share
    at_bridge, at_finger = waves.at_bridge, waves.at_finger
    hist_b, hist_f, to_finger, to_bridge = waves.hist_b, waves.hist_f, waves.to_finger, waves.to_bridge
    from_left, from_right, state, contacts = waves.from_left, waves.from_right, waves.state, waves.contacts
    bridge_out, vel_out, force_out, state_out, temp_out = (out.bridge_force, out.velocity, out.friction_force,
                                                           out.state, out.temperature)
    _loop(v_bow, f_bow, share, adm, z0, bridge_lag, bridge_taps, bridge_pad, finger_lag, finger_taps, finger_pad,
          force_lag, force_taps, gap_lag, gap_taps, every, hist_b, hist_f, to_finger, to_bridge, from_left, from_right,
          state, contacts, law, fstate, bridge_out, vel_out, force_out, state_out, temp_out, extras, travel, inv_ratio,
          span, tilt_bow, tilt_share, at_bridge, at_finger)


@njit(cache=True, error_model='numpy', _nrt=False)
def _loop(v_bow, f_bow, share, adm, z0, bridge_lag, bridge_taps, bridge_pad, finger_lag, finger_taps, finger_pad,
          force_lag, force_taps, gap_lag, gap_taps, every, hist_b, hist_f, to_finger, to_bridge, from_left, from_right,
          state, contacts, law, fstate, bridge_out, vel_out, force_out, state_out, temp_out, extras, travel, inv_ratio,
          span, tilt_bow, tilt_share, at_bridge, at_finger):
    """The loop proper, on simulate's records unpacked (their fields, by the same names). It
    takes the arrays as arguments of their own: reading them from the records inside the loop
    measured 15 % slower on the enhanced-thermal bench (thread time, interleaved A/B), the same
    on the rate-curve cases."""
    n_steps = v_bow.size
    n_fam, n_pts = from_left.shape
    size_b = hist_b.shape[1] // 2
    size_f = hist_f.shape[1] // 2
    gap_mask = to_finger.shape[2] - 1
    kb = bridge_taps.shape[1]
    kf = finger_taps.shape[1]
    kforce = force_taps.size
    y = 0.0
    for fam in range(n_fam):
        y += adm[fam]
    keep_temperature = temp_out.shape[0] > 0
    n_gap = gap_lag.size                            # families whose waves cross the gaps in steps
    coupled = n_gap < n_fam and n_pts > 1           # torsion on a bow of several points: _coupled_step
    moving = extras.shape[1] > 0
    into_bridge = at_bridge if moving else hist_b   # what the bridge kernel reads
    into_finger = at_finger if moving else hist_f   # what the finger kernel reads
    r = 0                                           # next output row
    for n in range(n_steps):
        slot = n & gap_mask
        for fam in range(n_fam):
            start = (n - bridge_lag[fam] - kb + 1) & (size_b - 1)
            from_left[fam, 0] = _dot(bridge_taps[fam], into_bridge[fam], start, bridge_pad[fam])
            start = (n - finger_lag[fam] - kf + 1) & (size_f - 1)
            from_right[fam, n_pts - 1] = _dot(finger_taps[fam], into_finger[fam], start, finger_pad[fam])
        for fam in range(n_gap):
            s0 = (n - gap_lag[fam]) & gap_mask
            s1 = (n - gap_lag[fam] - 1) & gap_mask
            a, b = gap_taps[fam, 0], gap_taps[fam, 1]
            for i in range(1, n_pts):
                from_left[fam, i] = a * to_finger[fam, i - 1, s0] + b * to_finger[fam, i - 1, s1]
                from_right[fam, i - 1] = a * to_bridge[fam, i, s0] + b * to_bridge[fam, i, s1]
        record = every > 0 and n == r * every
        if coupled:
            _coupled_step(n, v_bow, f_bow, share, tilt_bow, tilt_share, adm, slot, to_finger, to_bridge, from_left,
                          from_right, law, state, fstate, contacts, record, r, vel_out, force_out, state_out, temp_out,
                          keep_temperature)
        for i in range(0 if coupled else n_pts):
            v_h = 0.0
            for fam in range(n_fam):
                v_h += from_left[fam, i] + from_right[fam, i]
            u, normal = v_h - v_bow[n], f_bow[n] * _point_share(share, tilt_bow, tilt_share, n, i)
            temp = probe(law, fstate, i)
            f, st = contact(law, u, y, normal, state[i], fstate, i)
            state[i] = st
            for fam in range(n_fam):                # the waves leaving i: to the finger, to the bridge
                to_finger[fam, i, slot] = from_left[fam, i] + f * adm[fam]
                to_bridge[fam, i, slot] = from_right[fam, i] + f * adm[fam]
            if record:
                vel_out[r, i] = v_h + y * f
                force_out[r, i] = f
                state_out[r, i] = st
                if keep_temperature:
                    temp_out[r, i] = temp
        end_step(law, fstate)
        if record:
            r += 1
        pos_b = n & (size_b - 1)
        pos_f = n & (size_f - 1)
        for fam in range(n_fam):
            hist_b[fam, pos_b] = to_bridge[fam, 0, slot]
            hist_b[fam, pos_b + size_b] = to_bridge[fam, 0, slot]
            hist_f[fam, pos_f] = to_finger[fam, n_pts - 1, slot]
            hist_f[fam, pos_f + size_f] = to_finger[fam, n_pts - 1, slot]
            if moving:                              # on to the bridge and to the finger through the variable reads
                x = _read_between(hist_b[fam], size_b, n, travel[0] + extras[0, n] * inv_ratio[fam])
                at_bridge[fam, pos_b] = x
                at_bridge[fam, pos_b + size_b] = x
                x = _read_between(hist_f[fam], size_f, n, travel[0] + max(span[fam] - extras[1, n] * inv_ratio[fam],
                                                                          0.0))
                at_finger[fam, pos_f] = x
                at_finger[fam, pos_f + size_f] = x
        if moving:
            bridge_out[n] = 2.0 * z0 * _read_between(hist_b[0], size_b, n, travel[1] + 0.5 * extras[2, n])
        else:
            start = (n - force_lag - kforce + 1) & (size_b - 1)
            bridge_out[n] = 2.0 * z0 * _dot(force_taps, hist_b[0], start, 0)
