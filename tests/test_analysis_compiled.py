"""The analysis' compiled loops (analysis/compiled.py) and the sweep's shared plans (sweep.cell.cell_plan)
against what they stand for: NumPy's sums bit for bit, the main and partial slips of a
stick/slip record drawn by hand, the dot products and line fits to rounding, and a cell's plan
equal to the one simulate builds."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from bowedstring.analysis import compiled, slips
from bowedstring.analysis.periods import periodicity
from bowedstring.analysis import pitch
from bowedstring.analysis.pitch import frequency_from_crossings
from bowedstring.analysis.record import Record
from bowedstring.analysis.waveform import amplitude_trend
from bowedstring.run import build_plan
from bowedstring.sweep import Sweep, parse_range
from bowedstring.sweep.cell import cell_plan

ROUNDING = 1e-12        # relative: where the compiled loop sums in another order than NumPy (BLAS, lstsq)
LOWPASS_EXACT = 1e-10   # of the amplitude: the low pass against its gain, a period from the ends


def test_sums_are_numpys_bit_for_bit():
    """A mean, a sum and the per-period sums of np.add.reduceat come out of the compiled loops
    with NumPy's own rounding (its pairwise order), at lengths around its block sizes."""
    rng = np.random.default_rng(7)
    for n in list(range(0, 300)) + [1023, 1024, 1025, 8191, 8193, 100_003]:
        x = rng.standard_normal(n) * 1e3 + 0.1
        assert compiled.pairwise_sum(x, 0, n) == x.sum(), n
        if n:
            assert compiled.mean(x) == x.mean(), n
    x, speed = rng.standard_normal(50_000), 0.05 + 0.01 * rng.random(50_000)
    edges = np.round(np.arange(70) * 688.37).astype(np.int64)
    lengths = np.diff(edges)
    y = x - x.mean()
    for speed in (speed, np.full(x.size, 0.05)):          # the constant one: each length's mean summed once
        rms, v = compiled.period_levels(x, speed, edges)
        np.testing.assert_array_equal(rms, np.sqrt(np.add.reduceat(y[:edges[-1]] ** 2, edges[:-1]) / lengths))
        np.testing.assert_array_equal(v, np.add.reduceat(np.abs(speed[:edges[-1]]), edges[:-1]) / lengths)


def hand_record() -> Record:
    """Three points (weights 1/4, 1/2, 1/4), 100 record times at 1 kHz, f0 10 Hz, bow at
    0.0625 m/s; a slipping point moves at -v_b, a sticking one with the bow. The whole contact
    slips over [10, 20) (point 1 sticks at 15 alone: a stick of 1 time, bridged) and [50, 60),
    and once at 80 (one time: 2 % of the bow's travel); point 0 slips alone over [30, 33),
    points 1 and 2 over [35, 36) and [35, 37); point 1 slips on after the first main slip, to 25."""
    n, v_b = 100, 0.0625         # m/s, exact in the record's float32
    slipping = np.zeros((n, 3), bool)
    slipping[10:20] = slipping[50:60] = slipping[80] = True
    slipping[15, 1] = False
    slipping[20:25, 1] = True
    slipping[30:33, 0] = True
    slipping[35:36, 1] = True
    slipping[35:37, 2] = True
    velocity = np.where(slipping, -v_b, v_b).astype(np.float32)
    return Record(f0=10.0, q1=100.0, beta=0.1, start="helmholtz", sample_rate=1000.0, bridge_force=np.zeros(n),
                  every=1, bow_velocity=np.full(n, v_b), state=slipping.astype(np.int8), velocity=velocity,
                  weights=np.array([0.25, 0.5, 0.25]), points=np.arange(3), n_points=3)


def test_main_and_partial_slips_of_a_record_drawn_by_hand():
    """Main slips: the whole-contact slips with the one-time stick bridged (min_stick 0.02
    periods = 2 times), each with its share of the bow's travel v_b / f0: 9 (not 10: the bridged
    time adds nothing) and 10 times of 2 v_b dt, 0.18 and 0.2; the one-time slip at 80 (0.02) is
    dropped. Partial slips: point 0 at 30, points 1 and 2 at 35 (one event); point 1's run that
    overlaps a main slip is none. Held: every time but the 20 of whole-contact slipping."""
    rec = hand_record()
    on, off, share = slips.main_slips(rec, min_stick=0.02, min_share=0.1)
    np.testing.assert_array_equal(on, [10, 50])
    np.testing.assert_array_equal(off, [20, 60])
    np.testing.assert_allclose(share, [0.18, 0.2], rtol=ROUNDING)
    events, per_point = slips.partial_slip_onsets(rec, on, off)
    np.testing.assert_array_equal(events, [30, 35])
    assert [list(p) for p in per_point] == [[30], [35], [35]]
    assert slips.held_fraction(rec, 0, tolerance=0.05) == 0.8
    sticking = rec.state == 0
    by_hand = sum(float(sticking[j] @ rec.weights) for j in range(100)) / 100
    assert slips.stick_fraction(rec, 0) == pytest.approx(by_hand, rel=ROUNDING)


def test_resolution_merges_and_drops_short_partial_slips():
    """At a resolution of 3 times, point 1's and 2's partial slips at 35 (1 and 2 times long)
    are too short to count, and point 0's at 30 (3 times) stays."""
    rec = hand_record()
    on, off, _ = slips.main_slips(rec, min_stick=0.02, min_share=0.1)
    events, per_point = slips.partial_slip_onsets(rec, on, off, width=3)
    np.testing.assert_array_equal(events, [30])
    assert [list(p) for p in per_point] == [[30], [], []]


@pytest.mark.parametrize("stick", [0.9, 0.5, 0.05])
def test_partial_slips_of_random_records_follow_their_definition(stick):
    """On random stick/slip records (each point sticking with probability ``stick``, mostly
    sticking as in Helmholtz motion or mostly slipping), main slips at random: each point's
    partial slips are its runs of slipping that overlap no main slip and during which some point
    sticks, found here run by run, and the events are the runs of their union."""
    rng = np.random.default_rng(int(stick * 100))
    n, points = 400, 4
    state = np.where(rng.random((n, points)) < stick, 0, rng.choice([-1, 1], (n, points))).astype(np.int8)
    on = np.sort(rng.choice(n - 10, 6, replace=False))
    off = on + rng.integers(1, 10, on.size)
    main = np.zeros(n, bool)
    for a, b in zip(on, off):
        main[a:b] = True
    expected, union = [], np.zeros(n, bool)
    for i in range(points):
        slipping = np.concatenate(([False], state[:, i] != 0, [False]))
        starts, ends = np.flatnonzero(~slipping[:-1] & slipping[1:]), np.flatnonzero(slipping[:-1] & ~slipping[1:])
        kept = [a for a, b in zip(starts, ends) if not main[a:b].any() and (state[a:b] == 0).any()]
        expected.append(kept)
        for a, b in zip(starts, ends):
            union[a:b] |= a in kept
    rec = Record(f0=10.0, q1=100.0, beta=0.1, start="helmholtz", sample_rate=1000.0, bridge_force=np.zeros(n), every=1,
                 bow_velocity=np.ones(n), state=state, velocity=np.zeros((n, points), np.float32),
                 weights=np.full(points, 1 / points), points=np.arange(points), n_points=points)
    events, per_point = slips.partial_slip_onsets(rec, on, off)
    assert [list(p) for p in per_point] == expected
    padded = np.concatenate(([False], union))
    np.testing.assert_array_equal(events, np.flatnonzero(~padded[:-1] & padded[1:]))


def test_dot_products_and_line_fits_to_rounding():
    """The autocorrelation (dot products in the order that vectorises) and the straight-line
    slopes (closed form) agree with NumPy's np.dot and np.polyfit to ROUNDING."""
    rng = np.random.default_rng(3)
    fs, period = 1000.0, 0.0512
    t = np.arange(800) / fs
    x = np.sin(2 * np.pi * t / period) + 0.3 * np.sin(6 * np.pi * t / period + 1) + 0.01 * rng.standard_normal(t.size)
    r, lag = periodicity(x, fs, period, 0.06)
    y = x - x.mean()
    lags = np.arange(int(np.floor(0.94 * period * fs)), int(np.ceil(1.06 * period * fs)) + 1)
    by_numpy = [np.dot(y[:y.size - k], y[k:]) / np.sqrt(np.dot(y[:y.size - k], y[:y.size - k]) * np.dot(y[k:], y[k:]))
                for k in lags]
    assert r == pytest.approx(max(by_numpy), rel=ROUNDING)
    assert lag == pytest.approx(period, rel=0.01)
    times = 0.0068 * np.arange(40) + 1e-5 * rng.standard_normal(40)
    assert frequency_from_crossings(times) == pytest.approx(1 / np.polyfit(np.arange(40), times, 1)[0], rel=ROUNDING)
    # 20 periods of 700 samples of a square wave whose amplitude falls 0.01 Np (0.087 dB) a period
    x = np.exp(-0.01 * np.arange(20 * 700) / 700) * np.where(np.arange(20 * 700) % 70 < 35, 1.0, -1.0)
    trend = amplitude_trend(x, np.ones(x.size), 700.0, 1.0)
    assert trend == pytest.approx(-0.01 * 20 * np.log10(np.e), rel=0.01)
    rms = np.sqrt(np.add.reduceat((x - x.mean()) ** 2, np.arange(0, x.size, 700)) / 700)
    assert trend == pytest.approx(np.polyfit(np.arange(20), 20 * np.log10(rms), 1)[0], rel=ROUNDING)


def test_autocorrelation_at_any_lags_to_rounding():
    """The normalised autocorrelation at lags that run in fours (summed four at a time), in
    shorter runs and alone, and at a lag beyond the record's middle, against np.dot's, to ROUNDING."""
    y = np.random.default_rng(5).standard_normal(300) + 0.5
    lags = np.array([3, 5, 6, 7, 8, 9, 10, 11, 12, 13, 20, 21, 250])
    z = y - y.mean()
    by_numpy = [np.dot(z[:z.size - k], z[k:]) / np.sqrt(np.dot(z[:z.size - k], z[:z.size - k]) * np.dot(z[k:], z[k:]))
                for k in lags]
    np.testing.assert_allclose(compiled.autocorrelation(y, lags), by_numpy, rtol=ROUNDING)


def test_lowpass_has_the_butterworth_gain_away_from_the_ends():
    """pitch.lowpass on harmonics of f0 (one below, one at and one above its cutoff 10 f0): away
    from the ends each comes out scaled by the two-pass 4th-order Butterworth gain
    1 / (1 + (f / f_c)^8) with its phase kept, to LOWPASS_EXACT of the signal's amplitude, in
    the FFT length fast_size picks (here 10240 for 10077 samples, where a power of two would be
    16384) as in a transform eight times longer."""
    fs, f0 = 101312.7, 146.83
    t = np.arange(7317 + 1380) / fs                          # an analysis window and its margin at cello-D rate
    parts = [(3, 1.0, 0.3), (10, 0.5, 1.1), (17, 0.25, 2.0)]  # (harmonic, amplitude, phase)
    x = 0.2 + sum(a * np.sin(2 * np.pi * k * f0 * t + p) for k, a, p in parts)
    expected = 0.2 + sum(a / (1 + (k / 10) ** 8) * np.sin(2 * np.pi * k * f0 * t + p) for k, a, p in parts)
    assert pitch.fast_size(x.size + 2 * round(fs / f0)) == 10240
    inner = slice(round(fs / f0), -round(fs / f0))           # a period from each end
    np.testing.assert_allclose(pitch.lowpass(x, fs, f0)[inner], expected[inner], rtol=0, atol=LOWPASS_EXACT)


def same(a, b) -> bool:
    """Equal bit for bit: arrays by value and dtype, dataclasses field by field."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return a.dtype == b.dtype and np.array_equal(a, b)
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a))
    if isinstance(a, (tuple, list)):
        return type(a) is type(b) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b


@pytest.mark.parametrize("options", [{"hairs": 6}, {"hairs": 1, "start": "rest"},
                                     {"hairs": 6, "friction": "enhanced-thermal", "duration": 0.02}])
def test_a_cells_plan_is_the_plan_simulate_builds(options):
    """Cells that differ only in their force share one plan with the force replaced: every field
    of each equals that of build_plan for the same arguments."""
    sweep = Sweep("schelleng", (parse_range("force", "0.01:1:3"), parse_range("beta", "0.07:0.13:2")),
                  {"duration": 0.05} | options)
    for index in sweep.indices():
        arguments = sweep.arguments(index)
        assert same(cell_plan(arguments), build_plan(**arguments)), index
