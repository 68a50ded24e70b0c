"""The analysis' loops over a run's record, compiled (Numba; nogil, so that the cells of a sweep
analysed on threads run at once, sweep/execute.py; cached on disk like the kernel).

Each does what the NumPy computation named in its docstring does, in a pass or two over the
record. The sums behind the figures that meet a threshold keep NumPy's order of summation
(``pairwise_sum``: a mean, a sum over a period; np.cumsum's running sums), so that they give
NumPy's values bit for bit; the lagged dot products (NumPy: BLAS) and the straight-line slopes
(NumPy: lstsq) differ from NumPy's at rounding level only (tests/test_analysis_compiled.py says
how close: 1e-12 relative).
"""

from __future__ import annotations

import numpy as np
from numba import njit

JIT = {"cache": True, "nogil": True, "error_model": "numpy"}
BLOCK = 128              # NumPy's pairwise summation: blocks of up to this many, summed 8 at a time


@njit(**JIT)
def _block_sum(a, lo, n):
    """a[lo:lo + n].sum() for n <= BLOCK, in NumPy's order: 8 interleaved partial sums (n < 8:
    one after another)."""
    b = a[lo:lo + n]                                 # a slice: plain indices, which vectorise
    if n < 8:
        res = 0.0
        for i in range(n):
            res += b[i]
        return res
    r0, r1, r2, r3, r4, r5, r6, r7 = b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]
    whole = n - n % 8
    for i in range(8, whole, 8):
        r0 += b[i]
        r1 += b[i + 1]
        r2 += b[i + 2]
        r3 += b[i + 3]
        r4 += b[i + 4]
        r5 += b[i + 5]
        r6 += b[i + 6]
        r7 += b[i + 7]
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    for i in range(whole, n):
        res += b[i]
    return res


STACK = 64               # halvings of pairwise_sum: 2^64 elements would not fit in memory


@njit(**JIT)
def pairwise_stack():
    """The work space of ``pairwise_sum_in``: (start, length, stage) rows of its explicit stack
    and the partial sums, allocated once by a loop that sums many stretches."""
    return np.empty((3, STACK), np.int64), np.empty(STACK + 1)


@njit(**JIT)
def pairwise_sum(a, lo, n):
    """a[lo:lo + n].sum() as NumPy sums a contiguous float64 array, bit for bit (``pairwise_sum_in``)."""
    if n <= BLOCK:
        return _block_sum(a, lo, n)
    nodes, values = pairwise_stack()
    return pairwise_sum_in(a, lo, n, nodes, values)


@njit(**JIT)
def pairwise_sum_in(a, lo, n, nodes, values):
    """a[lo:lo + n].sum() in NumPy's order: halves (the first a multiple of 8 long) down to
    blocks of at most BLOCK (_block_sum), each pair of halves added. Walked with an explicit
    stack in ``nodes`` and ``values`` (``pairwise_stack``; a recursive function does not load
    from Numba's cache, and a stack allocated per call cost more than the sum of a period)."""
    if n <= BLOCK:
        return _block_sum(a, lo, n)
    start, length, stage = nodes[0], nodes[1], nodes[2]
    start[0], length[0], stage[0] = lo, n, 0
    top, count = 1, 0
    while top > 0:
        node = top - 1
        size = length[node]
        if size <= BLOCK:
            values[count] = _block_sum(a, start[node], size)
            count += 1
            top -= 1
            continue
        half = size // 2
        half -= half % 8
        if stage[node] == 0 and size - half <= BLOCK:       # both halves are blocks: no pushes
            values[count] = _block_sum(a, start[node], half) + _block_sum(a, start[node] + half, size - half)
            count += 1
            top -= 1
            continue
        if stage[node] == 2:                     # both halves summed: add them
            values[count - 2] += values[count - 1]
            count -= 1
            top -= 1
            continue
        first = start[node] + half * stage[node]
        start[top], length[top], stage[top] = first, half if stage[node] == 0 else size - half, 0
        stage[node] += 1
        top += 1
    return values[0]


@njit(**JIT)
def mean(a):
    """a.mean() of a contiguous float64 array, bit for bit."""
    return pairwise_sum(a, 0, a.size) / a.size


@njit(**JIT)
def every_point_slips(state):
    """(state != 0).all(axis=1): per record time, does every point slip?"""
    n, points = state.shape
    out = np.empty(n, np.bool_)
    for j in range(n):
        slipping = True
        for i in range(points):
            if state[j, i] == 0:
                slipping = False
                break
        out[j] = slipping
    return out


@njit(**JIT)
def runs(mask):
    """(on, off): the index intervals [on, off) where the 1-d boolean ``mask`` is True."""
    n = mask.size
    count = 0
    for j in range(n):
        if mask[j] and (j == 0 or not mask[j - 1]):
            count += 1
    on = np.empty(count, np.int64)
    off = np.empty(count, np.int64)
    k = 0
    for j in range(n):
        if mask[j] and (j == 0 or not mask[j - 1]):
            on[k] = j
        if mask[j] and (j == n - 1 or not mask[j + 1]):
            off[k] = j + 1
            k += 1
    return on, off


@njit(**JIT)
def indicator(on, off, n):
    """Boolean array of length n, True inside the intervals [on, off) (they may overlap)."""
    delta = np.zeros(n + 1, np.int64)
    for k in range(on.size):
        delta[on[k]] += 1
        delta[off[k]] -= 1
    out = np.empty(n, np.bool_)
    inside = 0
    for j in range(n):
        inside += delta[j]
        out[j] = inside > 0
    return out


@njit(**JIT)
def resolved(mask, width):
    """The 1-d boolean ``mask`` seen at a resolution of ``width`` indices: False gaps shorter than
    ``width`` between True runs filled, then True runs shorter than ``width`` dropped (width <= 1:
    ``mask`` itself)."""
    if width <= 1:
        return mask
    n = mask.size
    out = mask.copy()
    on, off = runs(~mask)
    for k in range(on.size):
        if on[k] > 0 and off[k] < n and off[k] - on[k] < width:
            out[on[k]:off[k]] = True
    on, off = runs(out)
    for k in range(on.size):
        if off[k] - on[k] < width:
            out[on[k]:off[k]] = False
    return out


@njit(**JIT)
def main_slips(state, velocity, weights, bow_velocity, every, gap, f0, record_step, min_share):
    """(on, off, share) of the main slips (slips.main_slips) of the record ``state`` and
    ``velocity`` (record time, point), ``bow_velocity`` per step (one record row per ``every``
    steps): whole-contact slips with sticks of at most ``gap`` record indices bridged, kept when
    their share of the bow's travel per nominal period 1/``f0`` is at least ``min_share`` or the
    record's end cuts them off. The slipped distance is summed in time order, as np.cumsum does."""
    n, points = state.shape
    whole = every_point_slips(state)
    on, off = runs(whole)
    if on.size:                                     # bridge short sticks between whole-contact slips
        keep = np.ones(on.size, np.bool_)
        for k in range(1, on.size):
            keep[k] = on[k] - off[k - 1] > gap
        kept = np.flatnonzero(keep)
        new_off = np.empty(kept.size, np.int64)
        for k in range(kept.size - 1):
            new_off[k] = off[kept[k + 1] - 1]
        new_off[kept.size - 1] = off[off.size - 1]
        on, off = on[kept], new_off
    # slipped[c]: the distance slipped over the first c record times at which every point slips
    before = np.zeros(n + 1, np.int64)              # record times, before j, at which every point slips
    slipped = np.zeros(n + 1)
    c, total = 0, 0.0
    for j in range(n):
        before[j] = c
        if whole[j]:
            v_string = weights[0] * np.float64(velocity[j, 0])
            for i in range(1, points):
                v_string += weights[i] * np.float64(velocity[j, i])
            total += bow_velocity[j * every] - v_string
            c += 1
            slipped[c] = total * record_step
    before[n] = c
    share = np.zeros(on.size)
    keep = np.zeros(on.size, np.bool_)
    for k in range(on.size):
        v_mid = bow_velocity[((on[k] + off[k] - 1) // 2) * every]
        travel = abs(v_mid) / f0
        if travel > 0:
            share[k] = np.sign(v_mid) * (slipped[before[off[k]]] - slipped[before[on[k]]]) / travel
        keep[k] = share[k] >= min_share or off[k] == n
    kept = np.flatnonzero(keep)
    return on[kept], off[kept], share[kept]


@njit(**JIT)
def partial_slips(state, on, off, width):
    """(event onsets, every point's onsets in point order, onsets per point) of the partial slips
    (slips.partial_slip_onsets), given the main slips [on, off): a point's runs of slipping that
    overlap no main slip and during which some point sticks, seen at a resolution of ``width``
    (``resolved``). One pass over the record, row by row; a row at which every point sticks
    while none was slipping ends and starts no run, and is only counted (most of a period in
    Helmholtz motion: a third less time there)."""
    n, points = state.shape
    in_main = np.zeros(n + 1, np.int64)              # record times before j inside a main slip
    part_sticks = np.zeros(n + 1, np.int64)          # record times before j at which some point sticks
    main = indicator(on, off, n)
    run_on = np.empty((points, n // 2 + 1), np.int64)     # each point's partial slips [run_on, run_off)
    run_off = np.empty((points, n // 2 + 1), np.int64)
    counts = np.zeros(points, np.int64)
    began = np.full(points, -1, np.int64)            # where each point's current run of slipping began
    open_runs = 0                                    # points whose run of slipping is under way
    for j in range(n + 1):
        sticking = 0
        if j < n:
            for i in range(points):
                sticking += state[j, i] == 0
            in_main[j + 1] = in_main[j] + main[j]
            part_sticks[j + 1] = part_sticks[j] + (sticking > 0)
        if open_runs == 0 and sticking == points:
            continue
        for i in range(points):
            slipping = j < n and state[j, i] != 0
            if slipping and began[i] < 0:
                began[i] = j
                open_runs += 1
            elif not slipping and began[i] >= 0:
                a = began[i]
                if in_main[j] == in_main[a] and part_sticks[j] > part_sticks[a]:
                    run_on[i, counts[i]] = a
                    run_off[i, counts[i]] = j
                    counts[i] += 1
                began[i] = -1
                open_runs -= 1
    anywhere = np.zeros(n, np.bool_)
    if width > 1:                                    # each point's slips at the resolution, then their union
        for i in range(points):
            row = resolved(indicator(run_on[i, :counts[i]], run_off[i, :counts[i]], n), width)
            first = runs(row)[0]
            counts[i] = first.size
            run_on[i, :counts[i]] = first
            anywhere |= row
    else:                                            # runs of one point are apart: each is a slip
        for i in range(points):
            for k in range(counts[i]):
                anywhere[run_on[i, k]:run_off[i, k]] = True
    onsets = np.empty(counts.sum(), np.int64)
    k = 0
    for i in range(points):
        onsets[k:k + counts[i]] = run_on[i, :counts[i]]
        k += counts[i]
    return runs(resolved(anywhere, width))[0], onsets, counts


@njit(**JIT, inline="always")
def _held(velocity, bow_velocity, every, j, tolerance):
    """Whether at record time ``j`` some point's velocity is within ``tolerance`` |v_bow| of the
    bow's (the bow holds the string there)."""
    v_bow = bow_velocity[j * every]
    limit = tolerance * abs(v_bow)
    for i in range(velocity.shape[1]):
        if abs(np.float64(velocity[j, i]) - v_bow) <= limit:
            return True
    return False


@njit(**JIT)
def held_fraction(velocity, bow_velocity, every, lo, tolerance):
    """slips.held_fraction: the fraction of record times from ``lo`` at which the bow holds the
    string (``_held``)."""
    n = velocity.shape[0]
    held = 0
    for j in range(lo, n):
        if _held(velocity, bow_velocity, every, j, tolerance):
            held += 1
    return held / (n - lo)


@njit(**JIT)
def slip_fraction(velocity, bow_velocity, every, lo, tolerance, on, off):
    """slips.slip_fraction: the fraction of record times from ``lo`` that lie in an interval
    [on, off) (disjoint, in order) and at which the bow holds no point (``_held``, negated)."""
    n = velocity.shape[0]
    count = 0
    for k in range(on.size):
        for j in range(max(on[k], lo), min(off[k], n)):
            if not _held(velocity, bow_velocity, every, j, tolerance):
                count += 1
    return count / (n - lo)


@njit(**JIT)
def stick_fraction(state, weights, lo):
    """slips.stick_fraction: the time average from ``lo`` of the weight of the points that stick
    (each row's weights summed in point order, where NumPy's matrix product uses BLAS)."""
    n, points = state.shape
    share = np.empty(n - lo)
    for j in range(lo, n):
        s = 0.0
        for i in range(points):
            if state[j, i] == 0:
                s += weights[i]
        share[j - lo] = s
    return mean(share)


@njit(**JIT)
def fold(x, fs, period, bins):
    """waveform.fold: the mean of ``x`` (mean removed) in ``bins`` phase bins of ``period`` [s]
    (np.bincount's sums, in time order)."""
    centre = mean(x)
    sums = np.zeros(bins)
    counts = np.zeros(bins, np.int64)
    for k in range(x.size):
        index = min(np.int64(np.mod((k + 0.5) / (fs * period), 1.0) * bins), bins - 1)
        sums[index] += x[k] - centre
        counts[index] += 1
    out = np.zeros(bins)
    for b in range(bins):
        if counts[b] > 0:
            out[b] = sums[b] / counts[b]
    return out


@njit(**JIT)
def _all_equal(a, n):
    """Whether a[:n] holds one value throughout (a constant bow speed)."""
    same = True
    for k in range(1, n):
        same &= a[k] == a[0]
    return same


@njit(**JIT)
def period_levels(x, speed, edges):
    """(RMS of ``x`` with its mean removed, mean |``speed``|) over each period [edges[k],
    edges[k + 1]) (waveform.amplitude_trend: np.add.reduceat's sums, bit for bit). A period's
    squares and magnitudes are made in a buffer of one period, which stays in the cache; under a
    constant ``speed`` the mean speed of a period depends on its length alone, and is summed
    once per length."""
    centre = mean(x)
    n = edges.size - 1
    rms, v = np.empty(n), np.empty(n)
    longest = 0
    for k in range(n):
        longest = max(longest, edges[k + 1] - edges[k])
    squares = np.empty(longest)
    magnitudes = np.empty(longest)
    nodes, values = pairwise_stack()
    constant = _all_equal(speed, edges[n])
    by_length = np.full(longest + 1, -1.0)          # constant speed: the mean speed of a period of each length
    for k in range(n):
        lo, length = edges[k], edges[k + 1] - edges[k]
        period, speeds = x[lo:lo + length], speed[lo:lo + length]        # slices: loops that vectorise
        for i in range(length):
            deviation = period[i] - centre
            squares[i] = deviation * deviation      # as NumPy's ** 2 (not a call of pow)
        rms[k] = np.sqrt((squares[0] + pairwise_sum_in(squares, 1, length - 1, nodes, values)) / length)
        if constant and by_length[length] >= 0:
            v[k] = by_length[length]
            continue
        for i in range(length):
            magnitudes[i] = abs(speeds[i])
        v[k] = (magnitudes[0] + pairwise_sum_in(magnitudes, 1, length - 1, nodes, values)) / length
        by_length[length] = v[k]
    return rms, v


FAST_SUMS = {"cache": True, "nogil": True, "error_model": "numpy", "fastmath": {"reassoc"}}
LAGS = 4                 # lags whose dot products one pass over the record sums together (_four_lags)


@njit(**FAST_SUMS)
def _lagged_dot(y, lag, length, first=0):
    """sum y[k] y[k + lag] over ``first`` <= k < ``length``, in whatever order vectorises (as BLAS's)."""
    a, b = y[first:length], y[first + lag:lag + length]      # slices: plain indices, which vectorise
    dot = 0.0
    for k in range(length - first):
        dot += a[k] * b[k]
    return dot


@njit(**FAST_SUMS)
def _four_lags(y, lag, length):
    """(sum y[k] y[k + lag + j] over k < ``length``, j = 0, 1, 2, 3): LAGS dot products in one
    pass, each y[k] loaded once for all four (twice as fast as four passes), in whatever order
    vectorises."""
    a = y[:length]
    b0, b1, b2, b3 = y[lag:lag + length], y[lag + 1:lag + 1 + length], y[lag + 2:lag + 2 + length], \
        y[lag + 3:lag + 3 + length]
    d0, d1, d2, d3 = 0.0, 0.0, 0.0, 0.0
    for k in range(length):
        v = a[k]
        d0 += v * b0[k]
        d1 += v * b1[k]
        d2 += v * b2[k]
        d3 += v * b3[k]
    return d0, d1, d2, d3


@njit(**JIT)
def autocorrelation(x, lags):
    """periods.periodicity's normalised autocorrelation of ``x`` (mean removed) at each of
    ``lags`` (0 where the overlap has no energy). Runs of LAGS consecutive lags share one pass
    over ``x`` for their dot products (``_four_lags``, over the shortest overlap of the four,
    each then completed over its own)."""
    n = x.size
    centre = mean(x)
    y = x - centre
    energy = np.zeros(n + 1)
    for k in range(n):
        energy[k + 1] = energy[k] + y[k] * y[k]
    dots = np.empty(lags.size)
    m = 0
    while m < lags.size:
        lag = lags[m]
        run = 1                                      # consecutive lags from m, up to LAGS
        while run < LAGS and m + run < lags.size and lags[m + run] == lag + run:
            run += 1
        if run == LAGS and n - lag - LAGS + 1 > 0:
            common = n - lag - LAGS + 1
            four = _four_lags(y, lag, common)
            for j in range(LAGS):
                dots[m + j] = four[j] + _lagged_dot(y, lag + j, n - lag - j, common)
            m += LAGS
        else:
            dots[m] = _lagged_dot(y, lag, n - lag)
            m += 1
    r = np.zeros(lags.size)
    for m in range(lags.size):
        length = n - lags[m]
        norm = np.sqrt(energy[length] * (energy[n] - energy[lags[m]]))
        if norm > 0:
            r[m] = dots[m] / norm
    return r


@njit(**JIT)
def falling_crossings(x, fs, arm_level):
    """pitch.falling_crossings: times [s] where ``x`` falls through zero after having been above
    ``arm_level`` times its maximum since the previous such crossing."""
    level = arm_level * np.max(x)
    times = np.empty(x.size)
    count = 0
    armed = False
    for i in range(x.size - 1):
        if x[i] > level:
            armed = True
        if armed and x[i] > 0 and x[i + 1] <= 0:
            times[count] = (i + x[i] / (x[i] - x[i + 1])) / fs
            count += 1
            armed = False
    return times[:count]


@njit(**JIT)
def slope(y):
    """Slope of the least-squares straight line through (k, y[k]), k = 0, 1, ... (np.polyfit's
    first coefficient, to rounding)."""
    n = y.size
    x_mean = (n - 1) / 2.0
    y_mean = 0.0
    for k in range(n):
        y_mean += y[k]
    y_mean /= n
    sxy, sxx = 0.0, 0.0
    for k in range(n):
        sxy += (k - x_mean) * (y[k] - y_mean)
        sxx += (k - x_mean) * (k - x_mean)
    return sxy / sxx
