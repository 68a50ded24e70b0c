"""The numba engine against the plain Python reference engine (engines/reference.py) on tiny runs:
bridge force to 1e-9 of its peak, per-point velocity and friction force to float32 rounding, and
the same stick/slip states."""

from importlib import resources

import numpy as np
import pytest

from bowedstring.engines.numba.friction_rate import curve_params, solve_rate_curve
from bowedstring.engines.reference import friction
from bowedstring.friction import friction_model
from bowedstring.run import build_plan, run_plan
from bowedstring.strings import Damping, String, Torsion, preset

STRING = String("test", 146.83, 0.69, 0.55, 2e-5, Damping(2e-5, 1.0, 1e-2), Torsion(5.2, 1.8, 30.0))
BRIDGE_TOL = 1e-9            # of the peak bridge force (the kernel's dot products use fastmath)
FLOAT32 = 2.0**-22           # relative: two float32 roundings
ROUNDING = 1e-12             # of the peak velocity: a sliding speed this small has no sign to check

CASES = {
    "point, helmholtz, torsion": dict(hairs=1, duration=0.02),
    "6 hairs, helmholtz, heavy": dict(hairs=6, force=1.0, duration=0.02),
    "6 hairs, slipping throughout": dict(hairs=6, force=0.002, duration=0.002),
    "6 hairs, hyperbolic, ramp from rest": dict(
        hairs=6, friction="hyperbolic", start="rest", acceleration=5.0, speed=0.1, duration=0.025),
    # short: in this transient the light hair next to the unloaded edge flickers at its sticking
    # limit and, with the points solved together (kernel.solve_contacts), rounding grows about
    # 10-fold every 50 steps from step ~350 (the kernel against itself, bow force perturbed by 1
    # part in 1e13: 2e-13 of the peak at step 300, 1e-8 at 600, saturating near 1e-5 after 1100)
    "6 hairs, correct tilt, hyperbolic, ramp from rest": dict(
        hairs=6, tilt="correct", friction="hyperbolic", start="rest", acceleration=5.0, speed=0.1, duration=0.0065),
    "3 hairs, incorrect tilt, helmholtz, ideal": dict(hairs=3, tilt="incorrect", ideal=True, duration=0.05),
    "6 hairs, incorrect tilt, impulse": dict(hairs=6, tilt="incorrect", start="impulse", force=0.3, speed=0.0,
                                             duration=0.01),
    "point, impulse, no bow force": dict(hairs=1, beta=0.0617, start="impulse", force=0.0, speed=0.0, duration=0.01),
    "6 hairs, edge off the grid, hyperbolic, ideal, decimated": dict(
        hairs=6, beta=0.0837, friction="hyperbolic", ideal=True, decimate=3, duration=0.02),
    "point, off the grid, bridge only": dict(hairs=1, beta=0.1234, force=0.3, record="bridge", duration=0.01),
    "6 hairs, thermal, helmholtz": dict(hairs=6, friction="thermal", duration=0.012),
    "point, thermal, ramp from rest": dict(hairs=1, friction="thermal", start="rest", acceleration=5.0, speed=0.1,
                                           duration=0.02),
    # short: the bridge-side hair's stick-slip chatter (from step 740 with the fitted heat constants)
    # amplifies rounding from 1e-12 of the peak at step 660 to 1e-9 by step 1000
    "6 hairs, enhanced thermal, heavy": dict(hairs=6, force=1.2, friction="enhanced-thermal", duration=0.008),
    "3 hairs, enhanced thermal, rod, correct tilt": dict(hairs=3, tilt="correct", friction="enhanced-thermal",
                                                         rosin="rod", duration=0.012),
    "point, enhanced thermal, three-root hysteresis": dict(hairs=1, force=2.0, friction="enhanced-thermal",
                                                           duration=0.02),
    # every contact slips every step: the heat balance's wash-out and implicit solve on every point
    "6 hairs, enhanced thermal, slipping throughout": dict(hairs=6, force=0.002, friction="enhanced-thermal",
                                                           duration=0.01),
}


def _outputs(plan, engine) -> dict:
    run = run_plan(plan, engine=engine)
    assert run.engine == engine and run.dataset.attrs["engine"] == engine
    ds = run.dataset
    empty = np.zeros((0, plan.bow.hairs))
    return {k: ds[k].values if k in ds else empty
            for k in ("bridge_force", "velocity", "friction_force", "state", "temperature")}


def assert_same_run(plan):
    """The numba and the reference engines give the same outputs for ``plan`` (run.run_plan)."""
    got, want = _outputs(plan, "numba"), _outputs(plan, "reference")
    assert {k: v.shape for k, v in got.items()} == {k: v.shape for k, v in want.items()}
    bridge = want["bridge_force"]
    np.testing.assert_allclose(got["bridge_force"], bridge, rtol=0, atol=BRIDGE_TOL * np.abs(bridge).max())
    for key in ("velocity", "friction_force", "temperature"):
        scale = np.abs(want[key]).max(initial=0.0)
        np.testing.assert_allclose(got[key], want[key], rtol=FLOAT32, atol=BRIDGE_TOL * scale, err_msg=key)
    if plan.every:
        # where a point has no normal force, its state is only the sign of its sliding speed
        v_bow = plan.v_bow[:: plan.every, None]
        unloaded = plan.f_bow[:: plan.every, None] * plan.bow.weights[None, :] == 0.0
        signless = unloaded & (np.abs(want["velocity"] - v_bow) <= ROUNDING * np.abs(want["velocity"]).max())
        bad = np.argwhere((got["state"] != want["state"]) & ~signless)
        assert bad.size == 0, f"states differ at (record, point) {bad[:5].tolist()}"


@pytest.mark.parametrize("options", CASES.values(), ids=CASES.keys())
def test_kernel_matches_reference(options):
    options = dict(options)
    string = STRING.idealised() if options.pop("ideal", False) else STRING
    assert_same_run(build_plan(string, **options))


def test_edge_off_the_grid():
    """The off-grid case really puts the bridge-side edge between grid points."""
    plan = build_plan(STRING, beta=0.0837, hairs=6, duration=0.001)
    tau = 2 * plan.positions[0] * plan.sample_rate / STRING.wave_speed
    assert 0.1 < tau % 1 < 0.9


@pytest.mark.skipif(not resources.files("bowedstring").joinpath("presets/strings.toml").is_file(),
                    reason="string presets not installed")
def test_kernel_matches_reference_cello_d():
    assert_same_run(build_plan(preset("cello-D"), hairs=6, duration=0.015))


@pytest.mark.parametrize("law", ["friction-curve", "hyperbolic"])
def test_friction_solve_matches_reference(law):
    """One point, u swept through stick, hysteresis and slip, from each previous state."""
    curve = friction_model(law)
    y, normal = 1.2, 0.2
    for previous in (-1, 0, 1):
        for u in np.linspace(-0.6, 0.6, 241):
            f, state, _ = solve_rate_curve(curve_params(curve), curve.mu_static, u, y, normal, previous, 0.0)
            f_ref, state_ref = friction(curve, u, y, normal, previous)
            assert state == state_ref, (previous, u)
            assert f == pytest.approx(f_ref, rel=1e-12, abs=1e-15), (previous, u)
