"""The analysis on canonical cases labelled by construction or by theory (issue 4; docs/analysis.md):
each regime of the Schelleng diagram, the ideal string's pitch, flattening with bow force,
Guettler's perfect start, partial slips; the measures on exact signals; bad input."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import bowedstring as bs
from bowedstring.analysis import REGIMES, Criteria
from bowedstring.analysis.periods import periodicity
from bowedstring.analysis.pitch import falling_crossings, frequency_from_crossings
from bowedstring.analysis.transients import transient_length
from bowedstring.analysis.waveform import sawtooth_similarity
from bowedstring.cli import app

CELLO = bs.preset("cello-D")
MU_S, MU_D, V_BOW = 1.2, 0.35, 0.05          # friction curve end points; default bow speed [m/s]


def schelleng_max_force(beta: float) -> float:
    """F_max = 2 Z0 v_b / ((mu_s - mu_d) beta) (Schelleng 1973, JASA 53)."""
    return 2 * CELLO.impedance * V_BOW / ((MU_S - MU_D) * beta)


def guettler_wedge(beta: float, force: float) -> tuple[float, float]:
    """Guettler's (2002, Acta Acustica 88, eqs. 8a-b) lossless limits on the acceleration [m/s^2] of a
    perfect start from rest at bow ``force`` [N]."""
    b, tp, z0 = beta, 1.0 / CELLO.f0, CELLO.impedance
    low = b * (1 - b) * force * (3 * MU_S - MU_D - 2 * math.sqrt(2 * MU_S**2 - MU_S * MU_D)) / (tp * z0)
    high = (b * (1 - b) * force * ((3 - 4 * b) * MU_S - MU_D
                                   - 2 * math.sqrt((1 - 2 * b) * (2 * (1 - b) * MU_S**2 - MU_S * MU_D)))
            / ((1 - 2 * b) * tp * z0))
    return low, high


def analyse(**kw):
    return bs.analyze(bs.simulate(**kw))


# --- the measures on exact signals -------------------------------------------------------------

def test_sawtooth_similarity_of_exact_waveforms():
    """1 for a sawtooth at any phase; 1/2 for a double sawtooth (only the even harmonics of the
    1/n series); (1/2) / sqrt(pi^2 / 6) for a sine at twice the frequency (its second harmonic)."""
    fs, period = 10_000.0, 0.01
    t = np.arange(2000) / fs
    saw = np.mod(t / period + 0.3, 1.0)
    assert sawtooth_similarity(saw, fs, period) == pytest.approx(1.0, abs=1e-3)
    assert sawtooth_similarity(np.mod(2 * t / period, 1.0), fs, period) == pytest.approx(0.5, abs=0.01)
    second = sawtooth_similarity(np.sin(4 * np.pi * t / period), fs, period)
    assert second == pytest.approx(0.5 / math.sqrt(math.pi**2 / 6), abs=0.01)


def test_periodicity_and_crossings_of_a_sine():
    fs, f = 20_000.0, 147.0
    x = np.sin(2 * np.pi * f * np.arange(4000) / fs)
    r, lag = periodicity(x, fs, 1 / 146.0, 0.06)
    assert r > 0.999 and lag == pytest.approx(1 / f, rel=1e-4)
    assert frequency_from_crossings(falling_crossings(x, fs)) == pytest.approx(f, rel=1e-6)


def test_transient_length_counts_periods_to_the_last_irregular_interval():
    period = 0.01
    regular = np.arange(30) * period
    assert transient_length(regular, period, 0.06, 25, True) == (0, True)
    onsets = np.concatenate(([0.0, 0.004, 0.009], 0.02 + regular))       # two extra slips first
    assert transient_length(onsets, period, 0.06, 25, True) == (2, True)
    late = np.concatenate((np.arange(60) * 0.5 * period, 0.3 + regular))  # 30 periods of double slips
    assert transient_length(late, period, 0.06, 25, True) == (25, False)
    assert transient_length(regular, period, 0.06, 25, False) == (25, False)


# --- regimes of the Schelleng diagram ----------------------------------------------------------

@pytest.mark.parametrize("hairs, force", [(1, 0.2), (6, 0.3)])
def test_helmholtz_mid_diagram(hairs, force):
    """beta 0.1, force well inside Schelleng's range (F_max 0.65 N), Helmholtz start: one main slip
    per period, a sawtooth, pitch within a few cents of f0."""
    assert force < 0.5 * schelleng_max_force(0.1)
    a = analyse(beta=0.1, force=force, hairs=hairs, duration=0.5)
    assert a.regime == "helmholtz"
    assert a.slips_per_period == 1.0 and a.sawtooth > 0.9 and a.periodicity > 0.95
    assert a.pitch_method == "flyback" and abs(a.flattening_cents) < 10
    assert a.transient_periods is None and a.transient_established is None
    d = a.to_dict()
    assert json.loads(json.dumps(d)) == d
    assert d["regime"] in REGIMES and d["criteria"] == Criteria().as_dict()


def test_double_slip_below_the_minimum_force():
    """Point bow from rest at beta 0.1: above the minimum force of such a start (between 0.03 and
    0.06 N here) Helmholtz motion, below it double slipping, two main slips per period that share
    the bow's travel, about half a period apart."""
    low, high = (analyse(beta=0.1, force=f, hairs=1, start="rest", duration=1.0) for f in (0.03, 0.06))
    assert high.regime == "helmholtz"
    assert low.regime == "double_slip" and low.slips_per_period == 2.0
    assert 0.3 < low.min_slip_spacing <= 0.5 and low.frequency_hz == pytest.approx(CELLO.f0, rel=0.01)


@pytest.mark.parametrize("beta, force, regime, slips", [(0.1, 0.0015, "double_slip", 2), (0.14, 0.00085, "double_slip", 2),
                                                     (0.1, 0.00085, "higher_type", 3)])
def test_helmholtz_start_below_the_minimum_force_settles_into_multiple_slipping(beta, force, regime, slips):
    """Point bow from a Helmholtz start just below the steady-state minimum force (1.7 mN at beta
    0.1, 1.0 mN at 0.14; docs/sweeps.md), run for 24 s, several decay times of the fundamental:
    a steady periodic motion with two (three, further below) slips per period, not a decay,
    although the contact sticks for less than half the Helmholtz sticking time."""
    a = analyse(beta=beta, force=force, hairs=1, duration=24.0)
    assert a.regime == regime and a.slips_per_period == slips
    assert a.stick_fraction / (1 - beta) < 0.5 and a.decay_resolved and abs(a.decay_ratio) < 0.1
    assert abs(a.amplitude_trend_db_per_period) < 0.005 and a.periodicity > 0.99
    assert a.min_slip_spacing > 0.3 and a.frequency_hz == pytest.approx(CELLO.f0, rel=0.01)


def test_finite_bow_holds_the_string_while_its_edges_slip():
    """Six hairs at beta 0.1, 10 mN (steady-state minimum 1.8 mN, docs/sweeps.md): a Helmholtz
    sawtooth with partial slips at the edges; the force-weighted sticking time is a fifth of
    1 - beta, but some hair sticks through most of the sticking phase, so the bow holds the
    string and the motion is Helmholtz motion, not decay."""
    a = analyse(beta=0.1, force=0.01, hairs=6, duration=0.5)
    assert a.regime == "helmholtz" and a.sawtooth > 0.9 and a.partial_slips_per_period > 1
    assert a.stick_fraction / 0.9 < 0.3 and a.held_fraction / 0.9 > 0.6


@pytest.mark.parametrize("hairs, force", [(1, 0.0), (1, 1e-4)])
def test_decaying_far_below_the_minimum_force(hairs, force):
    """Helmholtz start with no bow force (by construction a free decay) or 1e-4 N, 6 % of the
    minimum: the contact slips nearly all the time, nothing sustains the motion."""
    a = analyse(beta=0.1, force=force, hairs=hairs, duration=0.5)
    assert a.regime == "decaying"
    assert a.stick_fraction < 0.1 and a.frequency_hz is None and a.flattening_cents is None


def period_rms(run, t_end: float) -> float:
    """RMS [N] of the bridge force (mean removed) over the nominal period ending at ``t_end`` [s]."""
    fs = run.sample_rate
    x = run.bridge_force[int(round((t_end - 1 / CELLO.f0) * fs)):int(round(t_end * fs))]
    return float(np.std(x))


def test_decaying_below_the_minimum_force_over_the_decay_time():
    """Six hairs at beta 0.1, 0.6 mN (0.37 times the steady-state minimum force, 1.6 mN), run for
    3.5 s, longer than the fundamental's decay time tau1 = Q1 / (pi f0) = 3.18 s: the amplitude
    falls over the final tau1 by more than half the free string's 1/e (8.7 dB), measured here on
    the bridge force itself. At 0.5 s the same motion is still a ringing Helmholtz sawtooth that
    cannot be told from a sustained one."""
    tau1 = CELLO.partial_q(1) / (np.pi * CELLO.f0)
    run = bs.simulate(beta=0.1, force=6e-4, hairs=6, duration=3.5)
    fall_db = 20 * np.log10(period_rms(run, 3.5 - tau1) / period_rms(run, 3.5))
    assert fall_db > 8.686 / 2
    a = bs.analyze(run)
    assert a.regime == "decaying" and a.decay_resolved and a.decay_ratio > Criteria().max_decay_ratio
    assert a.free_decay_db_per_period == pytest.approx(8.686 * np.pi / CELLO.partial_q(1), rel=1e-3)


@pytest.mark.parametrize("hairs", [1, 6])
def test_steady_helmholtz_near_the_minimum_force(hairs):
    """beta 0.22, 1.1 mN, enhanced thermal, 8 s (about 1.2 times the steady-state minimum force of
    both bows, between 0.8 and 1.0 mN with the heat constants of docs/friction-thermal.md 2.6): a steady sawtooth whose RMS does not change between 3-4 s and
    7-8 s, the same for both bows within 3 %. Most of the six hairs creep a few mm/s off the bow
    at the static limit (labelled slipping), but the string moves with the bow: Helmholtz motion,
    not decay (issue 11, finding 1: it was labelled decaying from the hairs' states)."""
    runs = {h: bs.simulate(beta=0.22, force=1.1e-3, hairs=h, friction="enhanced-thermal", duration=8.0) for h in (1, hairs)}
    run = runs[hairs]
    fs = run.sample_rate
    late, early = (np.std(run.bridge_force[int(a * fs):int(b * fs)]) for a, b in ((7, 8), (3, 4)))
    assert late == pytest.approx(early, rel=0.01)
    assert late == pytest.approx(np.std(runs[1].bridge_force[int(7 * fs):]), rel=0.03)
    a = bs.analyze(run)
    assert a.regime == "helmholtz" and a.slips_per_period == 1 and a.decay_resolved
    assert abs(a.decay_ratio) < 0.1 and a.sawtooth > Criteria().min_sawtooth


@pytest.mark.parametrize("hairs", [1, 6])
def test_double_slip_below_the_minimum_force_near_the_bridge(hairs):
    """beta 0.04 (the seed's Fig. 8 column), 14 mN (0.7-0.8 times the minimum force, 17-20 mN), enhanced
    thermal, 8 s: the string at the bow reverses twice per period, each time for a stretch of
    the period, the bow's travel shared between two slips (surface sound)."""
    run = bs.simulate(beta=0.04, force=1.4e-2, hairs=hairs, friction="enhanced-thermal", duration=8.0)
    ds = run.dataset
    last = ds["time"].values >= 8.0 - 10 / CELLO.f0
    v = ds["velocity"].values[last].mean(axis=1)
    reversals = np.count_nonzero(np.diff((v < 0).astype(int)) == 1)       # the string moving against the bow
    assert reversals == pytest.approx(20, abs=1)
    a = bs.analyze(run)
    assert a.regime == "double_slip" and a.slips_per_period == 2 and a.min_slip_spacing > 0.3


@pytest.mark.parametrize("hairs", [1, 6])
def test_raucous_far_above_the_maximum_force(hairs):
    """3 N at beta 0.1 is 4.6 times Schelleng's maximum: the bridge force is not periodic."""
    assert 3.0 > 4 * schelleng_max_force(0.1)
    a = analyse(beta=0.1, force=3.0, hairs=hairs, duration=0.5)
    assert a.regime == "raucous"
    assert a.periodicity < 0.5 and a.frequency_hz is None


def harmonic_power_share(force: np.ndarray, fs: float, harmonics: int = 10) -> float:
    """Share of the bridge force's power below ``harmonics`` f0 that lies within 0.1 f0 of the
    harmonics of its strongest line near f0 (Hann window): about 1 for a periodic motion, less
    for a motion whose power spreads between the harmonics."""
    x = (force - force.mean()) * np.hanning(force.size)
    power = np.abs(np.fft.rfft(x, 8 * x.size)) ** 2
    f = np.fft.rfftfreq(8 * x.size, 1 / fs)
    near_f0 = np.abs(f - CELLO.f0) < 0.1 * CELLO.f0
    fundamental = f[near_f0][np.argmax(power[near_f0])]
    band = f < harmonics * CELLO.f0
    lines = np.abs(f / fundamental - np.round(f / fundamental)) * fundamental < 0.1 * CELLO.f0
    return float(power[band & lines].sum() / power[band].sum())


def test_raucous_between_the_periodicity_thresholds():
    """beta 0.1, 0.75 N, point bow, 1.5 times Schelleng's maximum force (with the torsional
    admittance; benchmarks/fmax.py): no two periods alike, the flybacks irregular and a fuzz of
    chatter on the ramps, more than a tenth of the power between the harmonics; raucous. Its
    autocorrelation at about 1/f0 lies between 0.5 and 0.9 (0.56), so this case pins the
    periodicity threshold: at 0.5 it would pass as periodic. (With the non-ringing kernels of
    issue 11 the earlier case, 1 N, is raucous far below 0.5; with the Helmholtz start's static
    deflection, 0.8 N, the case before, settles into a periodic higher type; 0.7 N gave 0.53
    over 10.6 periods and 0.49 over the 11.2 that the +-12 % lag search reads: the
    autocorrelation of an irregular motion wanders with the window.)"""
    run = bs.simulate(beta=0.1, force=0.75, hairs=1, duration=0.5)
    assert harmonic_power_share(run.bridge_force[-int(20 / CELLO.f0 * run.sample_rate):], run.sample_rate) < 0.9
    a = bs.analyze(run)
    assert a.regime == "raucous" and 0.5 < a.periodicity < Criteria().min_periodicity
    helmholtz = bs.simulate(beta=0.1, force=0.2, hairs=1, duration=0.5)     # the measure's reference
    assert harmonic_power_share(helmholtz.bridge_force[-int(20 / CELLO.f0 * run.sample_rate):], run.sample_rate) > 0.98


@pytest.mark.parametrize("case", [dict(force=0.2, hairs=1, duration=0.3), dict(force=0.3, hairs=6, duration=0.3),
                                  dict(force=0.03, hairs=1, start="rest", duration=1.0)])
def test_up_bow_reads_as_down_bow(case):
    """The string and the bow are symmetric under x -> -x: an up-bow run (negative speed) is the
    down-bow run mirrored, and its analysis is the same, regime, frequency, slips, flattening,
    partial slips and transient (Helmholtz motion of a point bow and six hairs, double slipping
    from rest)."""
    down, up = (analyse(beta=0.1, speed=v, **case).to_dict() for v in (V_BOW, -V_BOW))
    assert up["regime"] == down["regime"] and up["regime"] in ("helmholtz", "double_slip")
    for key, value in down.items():
        if isinstance(value, float):
            assert up[key] == pytest.approx(value, rel=1e-6, abs=1e-9), key
        else:
            assert up[key] == value, key


@pytest.mark.parametrize("hairs, force", [(1, 0.5), (6, 1.0)])
def test_higher_type_at_high_force_far_from_the_bridge(hairs, force):
    """beta 0.2 above Helmholtz motion's maximum force (0.32 N): a motion periodic at f0 with one
    slip per period but no sawtooth and a slip far shorter than beta T (an S-motion-like Raman
    higher type, Euphonics 9.7 B). 1-s runs: with the torsion of the six points solved within the
    step, the six-hair run still has one extra slip (0.18 periods after another) in the last 10
    periods of 0.5 s, none in those of 1 s; at 0.8 N, from the Helmholtz start with its static
    deflection, it has one in those of 1 s too, so the six-hair case is at 1 N."""
    assert force > schelleng_max_force(0.2)
    a = analyse(beta=0.2, force=force, hairs=hairs, duration=1.0)
    assert a.regime == "higher_type"
    assert a.periodicity > 0.9 and a.slips_per_period == 1.0 and a.sawtooth < 0.7
    assert a.main_slip_fraction < 0.5 * 0.2
    assert a.pitch_method == "autocorrelation" and abs(a.flattening_cents) < 30


@pytest.mark.parametrize("force, regime", [(0.05, "helmholtz"), (0.1, "higher_type")])
def test_one_slip_at_beta_02_is_helmholtz_only_with_its_flyback_and_slip_time(force, regime):
    """Cello D, point bow, friction curve, beta 0.2, Helmholtz start, 0.5 s: both motions are
    periodic with one slip per period and a sawtooth similarity above 0.8. Helmholtz motion's
    slip lasts the corner's trip from the bow to the bridge and back, beta T (longer when the
    corner is rounded), and its bridge force falls by 2 Z0 v_b / beta = 2 x 0.55 x 0.05 / 0.2 =
    0.275 N at the flyback (Euphonics 9.2). At 0.05 N the folded bridge force spans 0.275 N
    within 5 % and the slip lasts 1.0-1.2 beta T: Helmholtz motion. At 0.1 N the slip lasts
    0.83 beta T and the bridge force spans 1.6 x 0.275 N, a faster and shorter slip than the
    corner allows: a higher type (docs/analysis.md)."""
    a = analyse(string=CELLO, beta=0.2, force=force, hairs=1, duration=0.5)
    assert a.periodicity > 0.9 and a.slips_per_period == 1.0 and a.sawtooth > 0.8
    assert a.regime == regime
    span = a.flyback * 2 * CELLO.impedance * V_BOW / 0.2
    if regime == "helmholtz":
        assert span == pytest.approx(0.275, rel=0.05)
        assert 1.0 <= a.main_slip_fraction / 0.2 <= 1.2
    else:
        assert span > 1.25 * 0.275 and a.main_slip_fraction / 0.2 < 0.9


def test_a_rounded_corner_takes_its_width_off_the_flyback():
    """Near the minimum force (beta 0.22, 1.1 mN, enhanced thermal, 3 s) Helmholtz motion's
    corner is rounded over w periods: the slip lasts beta T + w T (it starts when the rounded
    corner's front arrives and ends when its back has returned), and a sawtooth of range A
    smoothed over w by a non-negative kernel keeps a range between A (1 - w) (a uniform kernel)
    and A. w = (slip time - beta T) / T, the slip read from the string's motion (the string more
    than 5 % of the bow speed off the bow's), leaves out the corner's faint tails, in which the
    string is at most 0.05 v_b off the bow, so they shift the range by at most 0.05. The folded
    bridge force's range, over 2 Z0 v_b / beta, lies in [1 - w - 0.05, 1] (measured 0.677 at
    w 0.28; by stick states, which count the tails in, w 0.32 and 1 - w 0.682), and the motion is
    Helmholtz motion."""
    a = analyse(beta=0.22, force=1.1e-3, hairs=1, friction="enhanced-thermal", duration=3.0)
    w = a.main_slip_fraction - 0.22
    assert w > 0.1
    assert 1 - w - 0.05 <= a.flyback <= 1.0
    assert a.regime == "helmholtz"


# --- pitch -------------------------------------------------------------------------------------

@pytest.mark.parametrize("hairs, force", [(1, 0.1), (6, 0.3)])
def test_ideal_string_plays_at_f0(hairs, force):
    """No stiffness, uniform damping, low force: Helmholtz motion at f0 within 0.5 cent."""
    a = analyse(beta=0.1, force=force, hairs=hairs, ideal=True, duration=0.5)
    assert a.regime == "helmholtz"
    assert abs(a.flattening_cents) < 0.5


def test_pitch_survives_ripples_that_cross_zero():
    """Helmholtz motion with strong Schelleng ripples (point bow, beta 0.138, 0.22 N): the
    low-passed force crosses zero between flybacks, so the flyback count overstates the pitch
    (199 Hz, -528 cents); the analysis notices that it disagrees with the period and reads the
    pitch from the period instead."""
    a = analyse(beta=0.1384, force=0.2164, hairs=1, duration=1.0)
    assert a.regime == "helmholtz"
    assert a.pitch_method == "autocorrelation"
    assert abs(a.flattening_cents) < 20


def test_flattening_rises_with_force_friction_curve():
    """Point bow, beta 0.05, friction curve: the flattening grows with force (hysteresis of the
    friction law, Euphonics 9.2); at low force stiffness leaves the note slightly sharp."""
    runs = [analyse(beta=0.05, force=f, hairs=1, duration=0.5) for f in (0.4, 0.6, 0.8, 1.0)]
    assert all(a.regime == "helmholtz" for a in runs)
    flat = np.array([a.flattening_cents for a in runs])
    assert np.all(np.diff(flat) > 0.5) and flat[0] < 0 < flat[-1]


def test_flattening_rises_with_force_thermal():
    """Six hairs, beta 0.05, enhanced thermal friction (Euphonics 9.7 B, Fig. 11): flattening rises
    with bow force. Needs the thermal friction laws (issue 3)."""
    runs = [analyse(beta=0.05, force=f, hairs=6, friction="enhanced-thermal", duration=0.5) for f in (0.4, 0.8, 1.2)]
    assert all(a.regime == "helmholtz" for a in runs)
    assert np.all(np.diff([a.flattening_cents for a in runs]) > 0)


# --- transients ---------------------------------------------------------------------------------

def test_perfect_start_inside_guettlers_wedge():
    """beta 0.18, 0.4 N from rest (the seed's Guettler column): an acceleration inside Guettler's
    wedge gives Helmholtz motion within two periods of the first slip; one far below it does not."""
    force = 0.4
    low, high = guettler_wedge(0.18, force)
    inside = 2.2
    assert low < inside <= high and 0.4 < 0.5 * low
    a = analyse(beta=0.18, force=force, hairs=1, start="rest", acceleration=inside, speed=None, duration=0.25)
    assert a.regime == "helmholtz" and a.transient_established and a.transient_periods <= 2
    slow = analyse(beta=0.18, force=force, hairs=1, start="rest", acceleration=0.4, speed=None, duration=0.25)
    assert not slow.transient_established and slow.transient_periods == 25


# --- partial slips ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def seed_run():
    """The seed's marked case (Euphonics 9.7 Figs. 11-13): beta 0.05, 1.22 N, six hairs, flat bow."""
    return bs.simulate(beta=0.05, force=1.22, hairs=6, duration=0.3)


def test_partial_slips_do_not_break_helmholtz(seed_run):
    """Spikes at the bridge-side edge: partial slips every period, most at point 0, and still
    Helmholtz motion; a point bow has none."""
    a = bs.analyze(seed_run)
    assert a.regime == "helmholtz" and a.partial_slips_per_period > 1
    per_point = np.array(a.partial_slips_per_point)
    assert per_point.size == 6 and np.argmax(per_point) == 0 and 0 in a.partial_slip_points
    point = analyse(beta=0.05, force=1.22, hairs=1, duration=0.3)
    assert point.partial_slips_per_period == 0 and point.partial_slip_points == ()


def test_a_zero_force_edge_is_left_out():
    """Correct tilt puts no force on the bridge-side edge, which then slips for ever without
    friction: it is no partial slip."""
    a = analyse(beta=0.05, force=1.22, hairs=6, tilt="correct", duration=0.3)
    assert a.regime == "helmholtz"
    assert a.partial_slips_per_point[0] == 0 and 0 not in a.partial_slip_points


def test_decimated_record_and_determinism(seed_run):
    full = bs.analyze(seed_run).to_dict()
    assert bs.analyze(seed_run).to_dict() == full
    decimated = bs.analyze(bs.simulate(beta=0.05, force=1.22, hairs=6, duration=0.3, decimate=4))
    assert decimated.regime == full["regime"] and decimated.frequency_hz == full["frequency_hz"]


# --- bad input ----------------------------------------------------------------------------------

def test_refuses_what_it_cannot_analyse():
    short = bs.simulate(hairs=1, duration=0.05)
    with pytest.raises(bs.ParameterError, match=r"too short to analyse: needs at least 11.2 periods \(76.3 ms\)"):
        bs.analyze(short)
    with pytest.raises(bs.ParameterError, match="record='all'"):
        bs.analyze(bs.simulate(hairs=1, duration=0.1, record="bridge"))
    with pytest.raises(bs.ParameterError, match="must be a bowedstring Run"):
        bs.analyze(short.dataset)
    with pytest.raises(bs.ParameterError, match="known: periods"):
        bs.analyze(short, window=3)
    with pytest.raises(bs.ParameterError, match="periods"):
        bs.analyze(short, periods=2)
    assert bs.analyze(short, periods=3).window_periods == 3


def invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_cli_analyze_prints_and_writes_json(tmp_path, seed_run):
    seed_run.to_netcdf(tmp_path / "run.nc")
    result = invoke("analyze", tmp_path / "run.nc", "--json", tmp_path / "a.json")
    assert result.exit_code == 0, result.output
    assert "helmholtz" in result.stdout and "partial_slip_points" in result.stdout
    written = json.loads((tmp_path / "a.json").read_text())
    assert written.pop("provenance")["bowedstring_version"] == bs.__version__
    assert written == bs.analyze(seed_run).to_dict()


def test_cli_simulate_json_has_the_analysis(tmp_path):
    result = invoke("simulate", "--beta", 0.18, "--force", 0.4, "--hairs", 1, "--start", "rest",
                    "--acceleration", 2.2, "--duration", 0.25, "--json", tmp_path / "s.json")
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["regime"] == "helmholtz" and summary["transient_periods"] <= 2
    assert {"slips_per_period", "frequency_hz", "flattening_cents", "partial_slips_per_period"} <= summary.keys()
    assert "regime" in result.stdout


@pytest.mark.parametrize("make, message", [
    (lambda p: p.write_text("not a run"), "could not be read as NetCDF"),
    (lambda p: xr.Dataset({"x": ("t", np.zeros(3))}).to_netcdf(p), "is not a bowedstring run"),
    (lambda p: bs.simulate(hairs=1, duration=0.03).to_netcdf(p), "too short to analyse"),
])
def test_cli_analyze_bad_input_exits_2(tmp_path, make, message):
    path = tmp_path / "bad.nc"
    make(path)
    result = invoke("analyze", path)
    assert result.exit_code == 2
    assert result.stderr.startswith("error: ") and message in result.stderr and "Traceback" not in result.output


@pytest.mark.parametrize("options", [{"start": "rest", "beta": 0.07, "force": 0.3},
                                     {"decimate": 3, "tilt": "correct", "hairs": 4},
                                     {"friction": "thermal", "hairs": 1, "force": 0.05}])
def test_a_simulated_run_is_analysed_as_its_dataset(options):
    """A simulated run is analysed from its engine outputs, without building its Dataset
    (analysis.record.Record.from_outputs): every figure equals that of the same run read back
    from its Dataset (as Run.load gives it), including a start from rest (the whole record), a
    decimated record with a point of zero force left out (the 'correct' tilt), and a thermal law."""
    run = bs.simulate(duration=0.3, **options)
    assert bs.analyze(run).to_dict() == bs.analyze(bs.Run(run.dataset)).to_dict()


@pytest.mark.parametrize("name", ["min_periodicity", "min_sawtooth", "min_slip_share", "min_stick_ratio",
                                  "min_double_slip_spacing", "held_tolerance", "max_decay_ratio"])
def test_shares_above_one_are_refused_by_name(name):
    """Each of these thresholds is a share (a correlation, a fraction of a period or of the bow
    speed): 1.5 is refused, naming the threshold and the range [0, 1]."""
    with pytest.raises(bs.ParameterError) as e:
        Criteria(**{name: 1.5})
    assert e.value.name == name and e.value.allowed == "must lie in [0, 1]"


def test_transient_length_at_its_edges_by_hand():
    """Main-slip onsets built by hand (period 1 s, tolerance 6 %, cap 25): two onsets one period
    apart are a perfect start (0 periods); onsets 0, 12.3, 25, 26, 27, 28 s settle at the third,
    25 periods after the first, which is still established at a cap of 25."""
    from bowedstring.analysis.transients import transient_length

    assert transient_length(np.array([0.0, 1.0]), 1.0, 0.06, 25, True) == (0, True)
    onsets = np.array([0.0, 12.3, 25.0, 26.0, 27.0, 28.0])
    assert transient_length(onsets, 1.0, 0.06, 25, True) == (25, True)
    assert transient_length(onsets, 1.0, 0.06, 24, True) == (24, False)


def test_a_recording_off_its_nominal_pitch_is_read_at_its_own_period():
    """A rising sawtooth 4 % sharp of the nominal f0 (inside the 6 % search): the analysis finds
    its own period 1 / (1.04 f0), folds and windows the final 10 of those periods (not of 1/f0),
    reads Helmholtz motion with one flyback per period and the pitch 1200 log2(1 / 1.04) = -67.9
    cents from the flybacks."""
    from bowedstring.analysis import analyze_recording

    fs, f0 = 48_000.0, 146.83
    f = 1.04 * f0
    t = np.arange(int(0.3 * fs)) / fs
    a = analyze_recording(np.mod(f * t, 1.0), fs, f0)
    assert a.regime == "helmholtz" and a.pitch_method == "flyback"
    # the autocorrelation's lag, refined by a parabola, within 0.1 % (1.7 cents); the flybacks' pitch closer
    assert a.period_s == pytest.approx(1 / f, rel=1e-3) and a.frequency_hz == pytest.approx(f, rel=1e-4)
    assert a.flattening_cents == pytest.approx(1200 * math.log2(1 / 1.04), abs=0.2)
    assert a.window_end_s - a.window_start_s == pytest.approx(10 / f, abs=1 / fs)
    assert a.slips_per_period == pytest.approx(1.0, abs=0.02) and a.sawtooth > 0.99


def test_a_moving_bow_is_analysed_where_its_gesture_ends():
    """A bow moving from beta 0.12 to 0.1 in the first 0.1 s of a 0.3-s run: the analysis of the
    final window reads the bow where the gesture left it, beta 0.1, both from the engine outputs
    and from the run's Dataset."""
    from bowedstring.motion import Table

    run = bs.simulate(beta=Table((0.0, 0.1, 0.3), (0.12, 0.1, 0.1)), hairs=1, force=0.2, duration=0.3)
    assert bs.analyze(run).beta == pytest.approx(0.1, abs=1e-9)
    assert bs.analyze(bs.Run(run.dataset)).beta == pytest.approx(0.1, abs=1e-9)


def test_a_recording_shorter_than_its_window_and_search_is_refused():
    """The analysis needs the window, 10 periods, at the longest period it searches, 1.12 / f0
    (the lag search's +-12 %): 11.2 nominal periods. A sawtooth of 11.1 periods is refused by name
    with that length; one of 11.3 periods is read."""
    from bowedstring.analysis import analyze_recording

    fs, f0 = 48_000.0, 146.83
    with pytest.raises(bs.ParameterError) as e:
        analyze_recording(np.mod(f0 * np.arange(int(11.1 * fs / f0)) / fs, 1.0), fs, f0)
    assert e.value.name == "recording" and "at least 11.2 periods" in e.value.allowed
    assert analyze_recording(np.mod(f0 * np.arange(int(11.3 * fs / f0)) / fs, 1.0), fs, f0).regime == "helmholtz"


@pytest.mark.parametrize("fall, regime", [(0.1, "helmholtz"), (0.5, "decaying")])
def test_a_recordings_amplitude_trend_by_construction(fall, regime):
    """A sawtooth of zero mean whose amplitude falls by ``fall`` dB per period (10^(-fall f t / 20);
    zero mean, so that each period's RMS about the window's mean is the amplitude's): the trend
    over the window reads -fall dB per period, and a fall beyond the criteria's 0.2 dB per period
    reads as decaying (a fast collapse), a slower one as Helmholtz motion."""
    from bowedstring.analysis import analyze_recording

    fs, f0 = 48_000.0, 146.83
    t = np.arange(int(0.3 * fs)) / fs
    a = analyze_recording((np.mod(f0 * t, 1.0) - 0.5) * 10 ** (-fall * f0 * t / 20), fs, f0)
    assert a.amplitude_trend_db_per_period == pytest.approx(-fall, rel=0.02) and a.regime == regime


def test_flyback_times_of_an_exact_sawtooth():
    """The flybacks of a rising sawtooth of 150 Hz that falls at t = (k + 0.3) / 150 s (a phase
    0.7 at t = 0) are found at those times, within one sample of 48 kHz, whatever its offset."""
    from bowedstring.analysis.pitch import flyback_times

    fs, f = 48_000.0, 150.0
    t = np.arange(int(0.1 * fs)) / fs
    found = flyback_times(np.mod(f * t + 0.7, 1.0) + 2.0, fs, 146.83)
    expected = (np.arange(15) + 0.3) / f
    inside = expected[(expected > 1.5 / f) & (expected < t[-1] - 1.5 / f)]      # the filter's edges left out
    assert all(np.min(np.abs(found - e)) < 1 / fs for e in inside) and len(found) >= len(inside)


def test_partial_resolution_bridges_the_flicker_of_a_hair(seed_run):
    """Near its sticking limit a hair flickers between stick and slip from step to step
    (docs/analysis.md); counted at a resolution of 0.01 periods (7 steps), those flickers are
    bridged and dropped, so the seed case has fewer partial-slip events per period than counted
    at every step, and still Helmholtz motion."""
    every_step = bs.analyze(seed_run)
    coarse = bs.analyze(seed_run, partial_resolution=0.01)
    assert coarse.partial_slips_per_period < every_step.partial_slips_per_period
    assert coarse.regime == every_step.regime == "helmholtz"


def test_the_free_decay_of_a_measured_string_is_its_tables():
    """The measured cello G2 string (examples/cello-g2-iwk.toml): its table gives the fundamental
    a damping ratio 2.90e-4, Q1 = 1 / (2 zeta) = 1724, so the free fundamental falls by
    20 log10(e) pi / Q1 = 0.01583 dB per period; the analysis reads that from the run and from its
    Dataset (the table rebuilt from the run's attributes)."""
    from pathlib import Path

    string = Path(__file__).resolve().parents[1] / "examples" / "cello-g2-iwk.toml"
    run = bs.simulate(string=str(string), hairs=1, force=0.3, duration=0.2)
    free = 20 * math.log10(math.e) * math.pi * 2 * 2.90e-4
    assert bs.analyze(run).free_decay_db_per_period == pytest.approx(free, rel=1e-4)
    assert bs.analyze(bs.Run(run.dataset)).free_decay_db_per_period == pytest.approx(free, rel=1e-4)


def test_a_run_too_large_to_load_is_analysed_over_its_final_span(monkeypatch):
    """Violin A (Q1 1182, tau1 = Q1 / (pi f0) = 0.855 s), a point bow from rest for 2 s: a run
    over the size limit is read over its final 2 tau1 = 1.71 s only (record.SPAN_S is 1 s), from
    its engine outputs and from its Dataset: the same final window (its end at 2 s, 10 periods
    of 1/441 Hz long), regime and pitch as the whole run, but no transient, whose start was not
    read."""
    run = bs.simulate(string="violin-A", hairs=1, beta=0.1, force=0.08, start="rest", duration=2.0)
    whole = bs.analyze(run)
    assert whole.regime == "helmholtz" and whole.transient_periods is not None
    monkeypatch.setattr("bowedstring.run.LOAD_LIMIT", 0)
    for part in (bs.analyze(run), bs.analyze(bs.Run(run.dataset))):
        assert part.transient_periods is None and part.transient_established is None
        assert part.window_end_s == pytest.approx(2.0) and part.window_start_s == pytest.approx(whole.window_start_s)
        assert part.window_end_s - part.window_start_s == pytest.approx(10 / part.frequency_hz, rel=2e-3)
        assert part.regime == whole.regime and part.frequency_hz == pytest.approx(whole.frequency_hz, rel=1e-9)


def test_the_lowpass_keeps_a_ramp_and_its_cutoff_stays_below_nyquist():
    """The flyback filter (analysis.pitch.lowpass, gain 1 / (1 + (f / f_c)^8), f_c = 10 f0 but at
    most 0.45 fs): a slow ramp passes unchanged to its ends (the odd reflection at each end
    continues a straight line); with f0 = fs / 10, f_c is 0.45 fs, not 10 f0 = fs, so a tone at
    0.49 fs keeps 1 / (1 + (0.49 / 0.45)^8) = 0.336 of its amplitude."""
    from bowedstring.analysis.pitch import lowpass

    fs, n = 8000.0, 4000
    ramp = 1.0 + np.arange(n) / n
    np.testing.assert_allclose(lowpass(ramp, fs, 146.83), ramp, atol=1e-3)
    t = np.arange(n) / fs
    tone = lowpass(np.sin(2 * np.pi * 0.49 * fs * t), fs, fs / 10)
    middle = tone[n // 4: 3 * n // 4]
    assert np.sqrt(2 * np.mean(middle**2)) == pytest.approx(1 / (1 + (0.49 / 0.45) ** 8), rel=0.05)


@pytest.mark.parametrize("name, refused, edge", [
    ("max_decay_db_per_period", 0.0, 1e-6),       # a fall of 0 dB per period would call every steady note decaying
    ("max_decay_db_per_period", -0.1, 50.0),
    ("period_tolerance", 0.0, 0.25),              # a period against another: (0, 25 %]
    ("period_tolerance", 0.26, 1e-3),
    ("lag_search", 0.0, 0.25),                    # the lag search: (0, 25 %] of 1/f0
    ("lag_search", 0.26, 1e-3),
    ("min_stick", 0.51, 0.5),                     # a bridged stick: at most half a period
    ("partial_resolution", 0.11, 0.1),
])
def test_thresholds_outside_their_range_are_refused_by_name(name, refused, edge):
    """Each threshold has a range (docs/analysis.md): a value outside it is refused naming the
    threshold, a value at its edge is taken."""
    with pytest.raises(bs.ParameterError) as e:
        Criteria(**{name: refused})
    assert e.value.name == name
    assert getattr(Criteria(**{name: edge}), name) == edge
