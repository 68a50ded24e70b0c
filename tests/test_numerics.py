"""Numerics of the scheme against theory: kernels that do not ring, a bridge force without
overshoot, the flyback's arrival time at the bridge, Schelleng's maximum bow force, convergence
of the multi-contact bow in the sample rate."""

import sys
from pathlib import Path

import numpy as np
import pytest

import bowedstring as bs
from bowedstring.plan import make_plan

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import convergence  # noqa: E402  (benchmarks/convergence.py: the grid-convergence cases)
import fmax  # noqa: E402  (benchmarks/fmax.py: the Helmholtz test and F_max formula of its scan)

SPEED = 0.05


def _plan(string, beta, hairs):
    return make_plan(string, bs.Bow(beta=beta, hairs=hairs), bs.BowMotion(bs.Constant(SPEED), bs.Constant(0.3)),
                     bs.friction_model(), duration=0.01)


@pytest.mark.parametrize("hairs", [1, 6])
@pytest.mark.parametrize("beta", [0.0617, 0.0837, 0.1])
def test_flexible_string_kernels_do_not_ring(ideal_string, beta, hairs):
    """A string without stiffness has a smooth, one-signed reflection function (McIntyre,
    Schumacher & Woodhouse 1983): every kernel of the loop, and the bridge-force tap, has taps of
    one sign, so no flyback comes back with an over- or undershoot. Betas on and off the grid."""
    plan = _plan(ideal_string, beta, hairs)
    for kernel in plan.bridge + plan.finger + (plan.force,):
        taps = kernel.taps * np.sign(kernel.taps.sum())
        assert taps.min() >= 0.0, f"negative tap {taps.min():.3g} against a peak of {taps.max():.3g}"


def test_stiff_string_loop_keeps_partials_and_q():
    """Cello D: the designed loop (bridge kernel, gaps, finger kernel) puts partials 1-40 at
    n f0 sqrt(1 + B' n^2) within 0.05 cent, and its loss per round trip, pi n / Q_n, gives each
    partial the damping law's Q within 5 % (hand formula of docs/strings.md, not the kernel)."""
    string = bs.preset("cello-D")
    plan = _plan(string, 0.0837, 6)
    n = np.arange(1, 41)
    f0, b = string.f0, string.inharmonicity
    f_n = n * f0 * np.sqrt(1 + b * n**2)
    d = string.damping
    q_n = (1 + b * n**2) / (d.eta_F + d.eta_A / (2 * np.pi * f_n) + d.eta_B * b * n**2)
    wdt = 2 * np.pi * f_n * plan.dt
    loop = plan.bridge[0].response(wdt) * plan.finger[0].response(wdt) * plan.gaps[0].response(wdt) ** (2 * (plan.bow.hairs - 1))
    error_cents = 1200 * np.log2(1 + np.angle(loop) / (2 * np.pi * n))
    assert np.abs(error_cents).max() < 0.05
    # a partial decays at sigma = pi f / Q, and a loop of loss -ln|H| and group delay
    # 2L / c_g, c_g = c (1 + 2 s) / sqrt(1 + s), s = B' n^2, loses -ln|H| = sigma 2L / c_g
    s = b * n**2
    group_delay = 2 * string.length / (string.wave_speed * (1 + 2 * s) / np.sqrt(1 + s))
    q = np.pi * f_n * group_delay / -np.log(np.abs(loop))
    np.testing.assert_allclose(q, q_n, rtol=0.05)


def _steady(string, beta, force, duration=0.5):
    return bs.simulate(string=string, beta=beta, force=force, speed=SPEED, hairs=1, duration=duration)


def test_bridge_force_peak_to_peak(ideal_string):
    """Ideal string, point bow in Helmholtz motion at 0.1 N, beta 0.1 (69 steps to the bridge and
    back): the bridge force's peak-to-peak over the last 10 periods is that of the independent
    lossy delay loop's bridge force (2 Z0 times the wave it sends to the bridge, no tap:
    benchmarks/lossy_delay.py) on the same motion within 1 %: the bridge-force tap does not
    overshoot. Both lie within 5 % of the ideal flyback 2 Z0 v_b / beta (Euphonics 9.2), 4.6 %
    below it: the ends' rounding of the corner (test below, docs/model.md)."""
    import lossy_delay  # noqa: PLC0415  (benchmarks/lossy_delay.py)

    beta, force = 0.1, 0.1
    run = _steady(ideal_string, beta, force)
    n = int(10 * run.sample_rate / ideal_string.f0)
    x = run.bridge_force[-n:]
    ratio = force / fmax.schelleng_fmax(ideal_string, beta)
    loop = lossy_delay.simulate(beta, ratio, ends=(0.125, 0.75, 0.125), periods=run.bridge_force.size / 690)
    y = loop.bridge_force[: run.bridge_force.size][-n:]
    assert np.ptp(x) == pytest.approx(np.ptp(y), rel=0.01)
    assert np.ptp(x) == pytest.approx(2 * ideal_string.impedance * SPEED / beta, rel=0.05)


def test_bridge_force_peak_to_peak_approaches_helmholtz_as_the_corner_sharpens(ideal_string):
    """The same motion (beta 0.1, 0.1 N): a plain lossy delay with sharp reflections (integer
    delays, no end filter: the referee's scheme) gives a peak-to-peak within 2 % of
    2 Z0 v_b / beta; the Schelleng ripples' staircase takes the rest. The package's ends round
    the corner over two steps (the non-negative delay of constant variance 1/4, reflection.py),
    which lengthens the slip and lowers the peak-to-peak; the deficit falls as the sample rate
    rises (x1, x2, x4: measured 4.6, 3.3, 2.5 %)."""
    import lossy_delay  # noqa: PLC0415  (benchmarks/lossy_delay.py)

    beta, force = 0.1, 0.1
    ideal = 2 * ideal_string.impedance * SPEED / beta
    sharp = lossy_delay.simulate(beta, force / fmax.schelleng_fmax(ideal_string, beta), periods=73)
    assert np.ptp(sharp.bridge_force[-6900:]) == pytest.approx(ideal, rel=0.02)
    deficits = []
    for k in (1, 2, 4):
        rate = k * ideal_string.wave_speed / 0.002
        run = bs.simulate(string=ideal_string, beta=beta, force=force, speed=SPEED, hairs=1, duration=0.5,
                          sample_rate=rate)
        deficits.append(1 - np.ptp(run.bridge_force[-int(10 * rate / ideal_string.f0):]) / ideal)
    assert 0 < deficits[2] < deficits[1] < deficits[0] < 0.05
    assert deficits[2] < 0.03


@pytest.mark.parametrize("beta", [0.0617, 0.1])
def test_flyback_reaches_the_bridge_x_over_c_after_the_slip(ideal_string, beta):
    """Helmholtz motion: each slip starts as the corner passes the bow on its way to the bridge,
    and the flyback reaches the bridge x_b / c later (Euphonics 9.2), within 1 step."""
    run = _steady(ideal_string, beta, 0.3, duration=0.2)
    slipping = run.dataset["state"].values[:, 0] != 0
    onsets = np.flatnonzero(slipping[1:] & ~slipping[:-1]) + 1
    x = run.bridge_force
    lo, hi = np.percentile(x, [2, 98])
    mid = 0.5 * (lo + hi)
    fall = np.flatnonzero((x[:-1] > mid) & (x[1:] <= mid))
    crossing = fall + (x[fall] - mid) / (x[fall] - x[fall + 1])        # [steps], interpolated
    expected = beta * ideal_string.length / ideal_string.wave_speed * run.sample_rate
    delays = [crossing[np.searchsorted(crossing, n)] - n for n in onsets[2:-2]]
    assert np.median(delays) == pytest.approx(expected, abs=1.0)


def _holds(string, beta, ratio):
    return fmax.held(_steady(string, beta, ratio * fmax.schelleng_fmax(string, beta)))


@pytest.mark.parametrize("beta", [0.05, 0.1, 0.15, 0.2])
def test_flexible_string_maximum_bow_force(stiff_string, beta):
    """A flexible string whose loss rises with frequency (fmax.flexible: Q 333 at partial 1 rising
    to 500), point bow, friction curve, Helmholtz start, 0.5-s runs, regime by the classifier:
    Helmholtz motion holds at 0.9 x Schelleng's F_max = 2 Z0 v_b / ((mu_s - mu_d) beta) and gives way by
    1.1 x, F_max within 10 % of the formula (benchmarks/fmax.py scans the edge: docs/model.md)."""
    string = fmax.flexible(stiff_string)
    assert _holds(string, beta, 0.9)
    assert not _holds(string, beta, 1.1)


@pytest.mark.parametrize("beta", [0.05, 0.1, 0.2])
def test_ideal_string_maximum_bow_force(ideal_string, beta):
    """The ideal string (every partial decaying at the fundamental's rate), point bow, friction
    curve, Helmholtz start, 0.5-s runs: Helmholtz motion at 0.9 x Schelleng's F_max, none at
    1.1 x. At beta 0.2 that motion is a slowly growing departure from an unstable orbit
    (test_helmholtz_motion_at_beta_02_grows_unstable_at_the_friction_slopes_rate); 0.5 s is
    too short for it to show from the Helmholtz start (docs/model.md, "Maximum bow force")."""
    assert _holds(ideal_string, beta, 0.9)
    assert not _holds(ideal_string, beta, 1.1)


def test_helmholtz_start_releases_at_the_first_corner(ideal_string):
    """Ideal Helmholtz motion carries a constant friction force, the slipping one mu(v_b / beta) F
    (Euphonics 9.2), and the start includes the static deflection it causes: at beta 0.1 and
    0.9 x Schelleng's F_max (above (mu_s - mu_d) / mu_s = 0.71 of it, where a start without that
    deflection sticks through the first corner's arrival) the string sticks from the start with
    mu(0.5 m/s) F = (0.35 + 0.4 e^-50 + 0.45 e^-5) F = 0.3530 F (Smith & Woodhouse 2000's curve,
    by hand), and the first slip begins when the corner first arrives: the start sets the bow in
    the middle of its sticking phase, so at (1 - beta) T0 / 2 = 310.5 steps, within 2."""
    beta = 0.1
    force = 0.9 * fmax.schelleng_fmax(ideal_string, beta)
    run = bs.simulate(string=ideal_string, beta=beta, force=force, speed=SPEED, hairs=1, duration=0.02)
    slipping = run.dataset["state"].values[:, 0] != 0
    first = int(np.argmax(slipping))
    assert first == pytest.approx(0.5 * (1 - beta) * run.sample_rate / ideal_string.f0, abs=2)
    friction = run.dataset["friction_force"].values[: first - 2, 0]
    np.testing.assert_allclose(friction, 0.3530 * force, rtol=0.01)


@pytest.mark.parametrize("ratio", [0.3, 0.6, 0.9])
def test_helmholtz_motion_at_beta_02_grows_unstable_at_the_friction_slopes_rate(ideal_string, ratio):
    """Why the ideal string has no steady Helmholtz motion at beta 0.2 and 0.05 m/s (Friedlander
    1953; Weinreich & Causse 1991): the slip speed v_b / beta = 0.25 m/s lies on the friction
    curve's falling part, |mu'| = 0.37 s/m, so a slipping point passes departures on with gain
    1 / (1 - a) and reflects a / (1 - a), a = Y F |mu'|. The largest Floquet multiplier of that
    loop linearised about ideal Helmholtz motion (benchmarks/lossy_delay.py ``multiplier``,
    power iteration: 1.018, 1.043, 1.068 per period at 0.3, 0.6, 0.9 x F_max, against the
    loss 0.995 per period alone) predicts the growth of the package's run's period-to-period
    change (1-s runs, from period 30, once the start's own transient has gone, while it is below
    5 % of the amplitude): measured 0.87-0.9 x lambda - 1, within 20 %. At beta 0.1 (slip speed 0.5 m/s, |mu'| = 0.03 s/m) the multiplier at 0.5 x is
    below 1 and the change does not grow."""
    import lossy_delay  # noqa: PLC0415  (benchmarks/lossy_delay.py)

    def growth(beta, r):
        run = bs.simulate(string=ideal_string, beta=beta, force=r * fmax.schelleng_fmax(ideal_string, beta),
                          speed=SPEED, hairs=1, duration=1.0)
        period = run.sample_rate / ideal_string.f0
        assert period == pytest.approx(690.0)
        v = run.dataset["velocity"].values[:, 0].astype(float)
        x = v[: v.size // 690 * 690].reshape(-1, 690)
        change = np.sqrt(np.mean(np.diff(x, axis=0) ** 2, axis=1))
        k = np.arange(30, change.size)
        linear = k[: np.argmax(change[k] > 0.05 * SPEED / beta) or k.size]
        return np.exp(np.polyfit(linear, np.log(change[linear]), 1)[0]), change

    predicted = lossy_delay.multiplier(0.2, ratio, ends=(0.125, 0.75, 0.125))
    assert predicted > 1.01
    measured, _ = growth(0.2, ratio)
    assert measured - 1 == pytest.approx(predicted - 1, rel=0.2)
    assert lossy_delay.multiplier(0.2, ratio, ends=(0.125, 0.75, 0.125), slope=False) < 1
    assert lossy_delay.multiplier(0.1, 0.5, ends=(0.125, 0.75, 0.125)) < 1
    _, change = growth(0.1, 0.5)
    assert change[-20:].mean() <= change[30:50].mean()


@pytest.mark.parametrize("beta", [0.05, 0.075, 0.1])
def test_cello_maximum_bow_force_with_torsion(beta):
    """Cello D with torsion: Helmholtz motion holds at 0.9 x F_max = (v_b / beta) / ((mu_s - mu_d)
    (1/(2 Z0) + 1/(2 Z_t))), the bow-point admittance including the torsional waves', and gives
    way by 1.3 x: F_max within 20 % of the formula (the scan: 1.0-1.2; the sticking friction is
    mu(v_b / beta) F, a little above mu_d F, so the limit lies a little above the formula. At
    beta >= 0.15 it gives way well below: docs/model.md, "Maximum bow force")."""
    string = bs.preset("cello-D")
    assert _holds(string, beta, 0.9)
    assert not _holds(string, beta, 1.3)


def test_kernel_is_a_plain_lossy_delay_loop_on_the_ideal_string(ideal_string):
    """Ideal string, beta 0.2 (a whole number of steps to the bridge), 0.7 x F_max: the bow-point
    velocity is, step by step over 0.5 s (73 periods), within 1e-6 m/s of an independent lossy
    delay loop with the same end filters and start (benchmarks/lossy_delay.py: integer delays,
    bisection for the friction root, the Helmholtz start with its static deflection), in
    Helmholtz motion over those 0.5 s (the orbit is unstable there, and the departure grows
    later: docs/model.md). The collapse of F_max at large beta on this string is the model's,
    not the kernel's."""
    import lossy_delay  # noqa: PLC0415  (benchmarks/lossy_delay.py)

    beta, ratio = 0.2, 0.7
    run = _steady(ideal_string, beta, ratio * fmax.schelleng_fmax(ideal_string, beta))
    assert 2 * beta * ideal_string.length / (ideal_string.wave_speed / run.sample_rate) == pytest.approx(138.0)
    ours = run.dataset["velocity"].values[:, 0]
    velocity = lossy_delay.simulate(beta, ratio, ends=(0.125, 0.75, 0.125), periods=ours.size / 690).velocity
    assert np.abs(ours - velocity[: ours.size]).max() < 1e-6
    assert fmax.held(run)


@pytest.mark.parametrize("case", ["spikes", "marked"])
def test_contact_spacing_on_1_and_2_steps(case):
    """Euphonics 9.7's spikes case (beta 0.0266, 2 N, friction curve) and the seed's marked case
    (beta 0.05, 1.22 N, enhanced thermal), cello D with torsion, 6 hairs over 10 mm, at sample
    rates k c / spacing, k = 1 and 2 (1-s runs, second half: 73 periods, enough that the count's
    sampling scatter, about 5 % over 36 periods, stays inside the bound): Helmholtz motion with partial
    slips (the seed's "spikes") at both; partial slips per period, counted at the coarse grid's
    resolution, within 10 %; the marked case's reverse-slip share and peak contact temperature
    within 10 %; the spikes case's reverse slips rare (under 1 % of the slipping time). The full
    table, k = 1, 2, 4, 8: benchmarks/convergence.py, docs/model.md "Grid convergence"."""
    m = {k: convergence.measure(case, k, 1.0) for k in (1, 2)}
    assert m[1]["regime"] == m[2]["regime"] == "helmholtz"
    assert m[2]["partial_slips_per_period"] > 5
    assert m[1]["partial_slips_per_period"] == pytest.approx(m[2]["partial_slips_per_period"], rel=0.10)
    if case == "marked":
        assert m[1]["reverse_share"] == pytest.approx(m[2]["reverse_share"], rel=0.10)
        assert m[1]["peak_temperature_K"] == pytest.approx(m[2]["peak_temperature_K"], rel=0.10)
    else:
        assert max(m[1]["reverse_share"], m[2]["reverse_share"]) < 0.01


@pytest.mark.parametrize("rate", [1.5, 9.0, 0.5])
def test_sample_rate_must_be_whole_steps_per_spacing(rate):
    """hairs > 1: the sample rate must put a whole number 1..8 of steps on the contact spacing."""
    string = bs.preset("cello-D")
    with pytest.raises(bs.errors.ParameterError, match="sample_rate"):
        bs.run.build_plan(string, hairs=6, duration=0.01, sample_rate=rate * string.wave_speed / 0.002)
