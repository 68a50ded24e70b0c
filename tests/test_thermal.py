"""Thermal friction (docs/friction-thermal.md): the diffusion memory, the calibration against the
steady friction curves, and the seed's case (Euphonics 9.7, Figs. 11-13) in the full simulator."""

import math

import numpy as np
import pytest
from signals import cents, flyback_times

import bowedstring as bs
from bowedstring.engines import get_engine
from bowedstring.engines.numba.friction_rate import TABLE_ERROR, curve_mu, curve_params, curve_table
from bowedstring.engines.numba.friction_thermal import MODES, SERIES_LIMIT, pack, washout_factor
from bowedstring.friction.thermal import Contact, diffusion_modes, enhanced_thermal, mode_steps, thermal
from bowedstring.plan import empty_outputs
from bowedstring.run import build_plan
from bowedstring.steady import steady_sliding

SEED = dict(hairs=6, beta=0.05, force=1.22, speed=0.05, start="helmholtz", duration=1.0)
DT = 0.002 / 202.6                  # the 6-hair cello-D step [s]


@pytest.fixture(scope="module")
def seed_runs():
    """The seed's case with each thermal law."""
    return {law: bs.simulate(friction=law, **SEED) for law in ("enhanced-thermal", "thermal")}


def test_diffusion_memory_is_one_over_sqrt_pi_t():
    """The sum of exponentials matches the half-space kernel 1/sqrt(pi t) within 0.2 % from dt/10
    to 10 s (Carslaw & Jaeger; docs/friction-thermal.md 2.4)."""
    lam, w = diffusion_modes(DT)
    t = np.geomspace(DT / 10, 10.0, 3000)
    approx = np.exp(-np.outer(t, lam)) @ w
    assert np.abs(approx * np.sqrt(np.pi * t) - 1).max() < 2e-3
    assert lam.size <= 30


@pytest.mark.parametrize("law", ["enhanced-thermal", "thermal"])
def test_modes_that_decay_below_rounding_hold_no_state(law):
    """The kernel keeps the state of the modes whose per-step decay is at least the machine
    epsilon, and the others' gains in the conductance: the run agrees with one that keeps every
    mode to rounding (0.05 s of the seed's case, shorter than the time a last-bit change takes
    to grow)."""
    plan = build_plan(friction=law, **(SEED | {"duration": 0.05}))
    params = pack(plan.friction, plan.dt)
    decay, gain = mode_steps(plan.friction.contact, plan.dt)
    held = decay >= np.finfo(float).eps
    assert 0 < held.sum() < decay.size
    assert np.array_equal(params.modes, np.stack([decay[held], gain[held]]))
    engine, forces = get_engine("numba"), []
    for modes in (params.modes, np.stack([decay, gain])):
        state, outputs = engine.start(plan), empty_outputs(plan)
        state = state._replace(params=params._replace(modes=modes),
                               fstate=np.zeros((plan.bow.hairs, MODES + modes.shape[1])))
        engine.advance(state, plan, outputs)
        forces.append(outputs["bridge_force"])
    assert np.abs(forces[0] - forces[1]).max() <= 1e-12 * np.abs(forces[1]).max()


def test_washout_factor_is_exp_to_rounding():
    """The kernel's one-step wash-out exp(-x) (a Taylor series below SERIES_LIMIT) against the
    library's exp, on both sides of the limit and down to 0: within two units in the last place."""
    x = np.concatenate([[0.0, 1e-300, SERIES_LIMIT], np.geomspace(1e-12, 3 * SERIES_LIMIT, 5000),
                        np.nextafter(SERIES_LIMIT, 0.0) - np.arange(50) * 1e-17])
    got = np.array([washout_factor(v) for v in x])
    want = np.array([math.exp(-v) for v in x])
    assert np.abs(got - want).max() <= np.spacing(1.0)            # 2 ulp of values just below 1
    assert washout_factor(0.0) == 1.0


@pytest.mark.parametrize("rosin", ["bow", "rod"])
def test_kernel_velocity_factor_is_its_formula(rosin):
    """The numba engine reads h(v) from a table of cubics (engines/numba/friction_rate.py): within TABLE_ERROR of
    a (v + v0)^-p on the table, its slope within 1e-6, convex throughout (the Newton iteration's
    premise), and exact beyond the table's end."""
    h = enhanced_thermal(rosin=rosin).velocity_factor
    params = curve_params(h)
    step, cubics = curve_table(h)
    end = step * len(cubics)
    assert end > 1.0
    s = np.concatenate([np.random.default_rng(1).uniform(0.0, end, 4000), step * np.arange(50), [end, 1.5 * end]])
    got = np.array([curve_mu(params, x) for x in s])
    assert np.abs(got[:, 0] - h.mu(s)).max() <= TABLE_ERROR
    assert np.abs(got[:, 1] - h.slope(s)).max() <= 1e-6 * np.abs(h.slope(0.0))
    assert got[:, 2].min() > 0.0
    beyond = s >= end
    np.testing.assert_allclose(got[beyond, 0], h.mu(s[beyond]), rtol=1e-15)


@pytest.mark.parametrize("law", ["thermal", "enhanced-thermal"])
@pytest.mark.parametrize("speed", [0.01, 0.05, 0.1, 0.3, 1.0])
def test_steady_sliding_reproduces_the_steady_curve(law, speed):
    """A point bow so light that the string hardly moves slides steadily at the bow speed; after
    0.4 s the friction coefficient is the steady curve's at that speed (the calibration's aim;
    the issue asks for 5 %, the discrete calibration gives it to 1e-4). kappa = 1: the run's
    contact is the calibration's. The run lasts until the substrate's wash-out, exp(-v t / l),
    has forgotten the start (15 wash-out times l / v after 0.5 s)."""
    duration = 0.5 + 15 * Contact().washout_length / speed
    (sliding, mu), = steady_sliding(law, [speed], duration=duration, kappa=1.0)
    assert sliding == pytest.approx(speed, rel=1e-3)
    assert mu == pytest.approx(float(bs.friction_model(law).steady.mu(sliding)), rel=1e-4)


def test_crossing_temperature_of_the_bow():
    """The heat constants put the enhanced law's crossing temperature (KY(T0) = 1) at the
    published 26.2 K for the cello bow; the rod's comes out above it (36.8 K published)."""
    assert enhanced_thermal("bow").crossing_temperature(DT) == pytest.approx(26.2, abs=0.3)
    assert enhanced_thermal("rod").crossing_temperature(DT) > 30.0
    assert thermal().crossing_temperature(DT) is None


def test_calibration_tables_fall_with_temperature():
    """mu(T) runs from mu_s = 1.2 cold towards mu_d = 0.35 hot; KY(T) falls monotonically."""
    for model, cold in ((thermal(), 1.2), (enhanced_thermal(), 1.2 / 0.5 * 0.27**0.4)):
        step, table = model.calibration(DT)
        assert table[0] == pytest.approx(cold, rel=0.02)
        assert np.all(np.diff(table) <= 1e-12)
    assert thermal().calibration(DT)[1][-1] == pytest.approx(0.35, abs=1e-3)


def test_yield_scale_only_scales_temperature():
    """Scaling p_cal scales every temperature and leaves the mechanics alone
    (docs/friction-thermal.md 2.5): double p_cal, same forces, twice the temperatures."""
    base = bs.friction.ThermalFriction("thermal", "plastic", thermal().steady)
    hot = bs.friction.ThermalFriction("thermal", "plastic", thermal().steady,
                                      contact=Contact(yield_scale=2 * Contact().yield_scale))
    runs = [bs.simulate(hairs=1, beta=0.1, force=0.5, friction=m, duration=0.02) for m in (base, hot)]
    a, b = (r.dataset for r in runs)
    np.testing.assert_allclose(b.friction_force, a.friction_force, rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(b.temperature, 2 * a.temperature, rtol=1e-4, atol=1e-4)


def test_seed_case_stays_in_helmholtz_motion(seed_runs):
    """Enhanced law, the seed's case: one flyback per period at f0 throughout the second half."""
    run = seed_runs["enhanced-thermal"]
    f0 = bs.preset("cello-D").f0
    times = flyback_times(run.bridge_force[run.bridge_force.size // 2:], run.sample_rate, f0)
    periods = np.diff(times)
    assert abs(cents(1 / periods.mean(), f0)) < 20
    assert np.all(np.abs(periods * f0 - 1) < 0.05)


@pytest.mark.parametrize("law", ["thermal", "enhanced-thermal"])
def test_temperatures_finite_and_non_negative(seed_runs, law):
    t = seed_runs[law].dataset["temperature"].values
    assert np.all(np.isfinite(t)) and t.min() >= 0.0
    assert t.max() > 1.0


def _mean_and_swing(run):
    """Mean temperature [K] over the second half of the run, all points, and the swing per
    period (max - min within each period, mean over periods and points)."""
    t = run.dataset["temperature"].values
    half = t[t.shape[0] // 2:]
    period = int(round(run.sample_rate / bs.preset("cello-D").f0))
    cycles = half[: half.shape[0] // period * period].reshape(-1, period, t.shape[1])
    return half.mean(), (cycles.max(1) - cycles.min(1)).mean()


def test_crossing_temperature_is_published_on_the_seed_step():
    """The calibration's first fact: the cello bow's crossing temperature is WG25's 26.2 K at the
    seed's 6-hair step, within 0.5 %."""
    assert enhanced_thermal().crossing_temperature(DT) == pytest.approx(26.2, rel=0.005)


@pytest.mark.xfail(strict=True, reason="known misfit (docs/friction-thermal.md 2.6): with T0 = 26.2 K this heat "
                   "model's peak is 35.8 K, T_peak / T0 = 1.37; no fixed-spot second path with a steady state "
                   "within the run brings it below 1.25")
def test_enhanced_peak_is_the_seeds(seed_runs):
    """The calibration's second fact: the enhanced law's peak on the seed's marked case is the
    seed's 27 K (Euphonics 9.7, Fig. 12) with T0 = 26.2 K (WG25), T_peak / T0 = 27 / 26.2 within
    the issue's 15 %. Strict: it fails the day the model meets it, so that the mark comes off."""
    t0 = enhanced_thermal().crossing_temperature(DT)
    peak = seed_runs["enhanced-thermal"].summary()["max_temperature_rise_k"]
    assert peak / t0 == pytest.approx(27.0 / 26.2, rel=0.15)


def test_original_law_mean_and_swing_are_published(seed_runs):
    """The original law's published example (Euphonics 9.6: a contact mean near 70 C, 50 K above
    a 20 C room, swinging by about 30 K per cycle), here on the seed's case, within 20 % each;
    the old constants gave 19 K and 52 K."""
    mean, swing = _mean_and_swing(seed_runs["thermal"])
    assert mean == pytest.approx(50.0, rel=0.20)
    assert swing == pytest.approx(30.0, rel=0.20)


def _branches(ds, point, force):
    """Mean f/F over 20-50 % of each main slip's peak sliding speed, on the way up and back. A main
    slip is one whose peak sliding speed reaches half the record's largest (partial slips, a few
    percent of the slip speed, barely heat the contact)."""
    dv = 0.05 - ds.velocity.values[:, point]
    mu = ds.friction_force.values[:, point] / force
    slipping = ds.state.values[:, point] == 1
    up, down = [], []
    edges = np.flatnonzero(np.diff(slipping.astype(int)))
    for a, b in zip(edges[:-1] + 1, edges[1:] + 1):
        if not slipping[a] or b - a < 20:
            continue
        speed, k = dv[a:b], int(np.argmax(dv[a:b]))
        if speed[k] < 0.5 * dv.max():
            continue
        band = (speed > 0.2 * speed[k]) & (speed < 0.5 * speed[k])
        if band[:k].any() and band[k:].any():
            up.append(mu[a:b][:k][band[:k]].mean())
            down.append(mu[a:b][k:][band[k:]].mean())
    return np.array(up), np.array(down)


@pytest.mark.parametrize("law", ["thermal", "enhanced-thermal"])
def test_friction_loop_is_hysteretic(seed_runs, law):
    """The contact heats during the slip, so the friction on the way back to sticking lies below
    that on the way out at the same sliding speed (Smith & Woodhouse 2000; the seed's Fig. 13)."""
    ds = seed_runs[law].dataset.isel(time=slice(50000, None))
    for point in (0, 2, 5):
        up, down = _branches(ds, point, SEED["force"] / SEED["hairs"])
        assert up.size > 50            # the main slips of 0.5 s at 146.8 Hz: 73
        assert np.median(down) < np.median(up) - 0.1


@pytest.mark.parametrize("options, name", [
    (dict(friction="enhanced-thermal", rosin="violin"), "rosin"),
    (dict(friction="thermal", rosin="bow"), "rosin"),
    (dict(friction="friction-curve", ambient=25.0), "ambient"),
    (dict(friction="thermal", ambient=-300.0), "ambient"),
    (dict(friction="enhanced-thermal", ambient=float("nan")), "ambient"),
    (dict(friction="thermal", kappa=0.0), "kappa"),
])
def test_bad_thermal_options(options, name):
    with pytest.raises(bs.ParameterError) as e:
        bs.build_plan(duration=0.01, **options)
    assert e.value.name == name
