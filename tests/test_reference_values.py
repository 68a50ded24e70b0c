"""Reference values worked by hand, not computed by the code under test: friction-law values at
given sliding speeds, the thermal laws' steady temperature and constants, the contact points'
positions and weights, bad bows named with their value and range, the 6-hair sample rate, the
idealised string's Q, the periodicity threshold on a signal built with a known periodicity, and a
sweep store that refuses to resume when any option that decides its results has changed.

Each expected number below is written out from its formula and the cited constants, so a
plausible slip in the shared model code (an amplitude, a sign, an offset) changes the answer.
docs/testing.md lists which mutants each of these tests was added to kill."""

from __future__ import annotations

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from bowedstring.bow import Bow
from bowedstring.cli import app
from bowedstring.errors import ParameterError
from bowedstring.friction import friction_curve, hyperbolic
from bowedstring.motion import Constant, Gesture, Table
from bowedstring.plan import make_plan
from bowedstring.run import build_plan, simulate
from bowedstring.strings import Damping, String, Torsion, preset


# Smith & Woodhouse (2000) friction curve: mu(s) = 0.35 + 0.4 exp(-s / 0.01) + 0.45 exp(-s / 0.1)
@pytest.mark.parametrize("speed, expected", [
    (0.0, 1.2),                                                    # mu_s = 0.35 + 0.4 + 0.45
    (0.01, 0.35 + 0.4 * math.exp(-1.0) + 0.45 * math.exp(-0.1)),   # 0.35 + 0.147152 + 0.407185
    (0.05, 0.35 + 0.4 * math.exp(-5.0) + 0.45 * math.exp(-0.5)),   # 0.625633
    (0.2, 0.35 + 0.4 * math.exp(-20.0) + 0.45 * math.exp(-2.0)),   # 0.410901
    (-0.05, 0.35 + 0.4 * math.exp(-5.0) + 0.45 * math.exp(-0.5)),  # the sign of the sliding is ignored
])
def test_friction_curve_values(speed, expected):
    assert friction_curve().mu(speed) == pytest.approx(expected, rel=1e-12)


# hyperbolic law mu_d + (mu_s - mu_d) v0 / (v0 + s) with mu_s 1.2, mu_d 0.35, v0 0.025 m/s
@pytest.mark.parametrize("speed, expected", [
    (0.0, 1.2),
    (0.025, 0.35 + 0.85 * 0.5),             # 0.775: half-way at s = v0
    (0.05, 0.35 + 0.85 / 3.0),              # 0.633333
    (1.0, 0.35 + 0.85 * 0.025 / 1.025),     # 0.370732
])
def test_hyperbolic_values(speed, expected):
    law = hyperbolic()
    assert law.mu(speed) == pytest.approx(expected, rel=1e-12)
    assert law.mu_static == pytest.approx(1.2, rel=1e-12)


@pytest.mark.parametrize("kind, term, speeds, expected", [
    ("power", (0.3, 0.02, 0.5), (0.0, 0.03), (-0.15 * 0.02**-1.5, -0.15 * 0.05**-1.5)),   # -a p (s + v)^(-p-1)
    ("hyperbolic", (0.85, 0.025, 0.0), (0.025,), (-0.85 * 0.025 / 0.05**2,)),              # -a v / (v + s)^2
    ("exponential", (0.4, 0.01, 0.0), (0.01,), (-40.0 * math.exp(-1.0),)),                  # -(a / v) e^(-s/v)
])
def test_rate_curve_slopes_by_hand(kind, term, speeds, expected):
    from bowedstring.friction import RateCurve

    law = RateCurve("test", 0.35, ((kind, *term),))
    np.testing.assert_allclose(law.slope(np.array(speeds)), expected, rtol=1e-12)
    from bowedstring.engines.numba.laws import compiled_law

    assert compiled_law(law).n_state(law, 1e-5) == 0                # a rate curve keeps no state


def test_friction_slopes_at_zero():
    # d mu / ds at s = 0: friction curve -0.4 / 0.01 - 0.45 / 0.1 = -44.5 s/m; hyperbolic -(mu_s - mu_d) / v0 = -34 s/m
    assert friction_curve().slope(0.0) == pytest.approx(-44.5, rel=1e-12)
    assert hyperbolic().slope(0.0) == pytest.approx(-34.0, rel=1e-12)


def test_six_hair_positions_and_tilt_weights():
    # beta 0.1 on a 0.69 m string: centre 69 mm; 6 points over 10 mm: 64, 66, ..., 74 mm, 2 mm apart
    bow = Bow(beta=0.1, hairs=6, width=0.010)
    np.testing.assert_allclose(bow.positions(0.69), [0.064, 0.066, 0.068, 0.070, 0.072, 0.074], rtol=0, atol=1e-15)
    assert bow.spacing == pytest.approx(0.002, rel=1e-15)
    # correct tilt: force rising linearly from 0 at the bridge-side edge to twice the mean at the far edge
    np.testing.assert_allclose(Bow(0.1, 6, 0.010, "correct").weights, [0.0, 0.4, 0.8, 1.2, 1.6, 2.0], atol=1e-15)
    np.testing.assert_allclose(Bow(0.1, 6, 0.010, "incorrect").weights, [2.0, 1.6, 1.2, 0.8, 0.4, 0.0], atol=1e-15)
    np.testing.assert_allclose(Bow(0.1, 3, 0.010, (1, 2, 3)).weights, [0.5, 1.0, 1.5], atol=1e-15)


def test_six_hair_sample_rate_is_one_gap_per_step():
    # cello D (f0 146.83 Hz, L 0.69 m): c = 2 L f0 = 202.6254 m/s; a gap of 2 mm per step: fs = c / 2 mm
    plan = build_plan(string="cello-D", beta=0.1, hairs=6, width=0.010, duration=1e-3)
    assert plan.sample_rate == pytest.approx(2 * 0.69 * 146.83 / 0.002, rel=1e-9)      # 101 312.7 Hz
    point = build_plan(string="cello-D", beta=0.1, hairs=1, duration=1e-3)
    assert point.sample_rate == pytest.approx(2 * 0.69 * 146.83 / 0.002, rel=1e-9)      # the same by default



def test_the_sample_rate_ceiling_holds_for_a_narrow_bow():
    """5 hairs over 1 mm on cello D: a spacing of 0.25 mm, c / spacing = 202.6254 / 0.00025 =
    810.5 kHz, below the 5 MHz ceiling; 6 steps per gap (4.863 MHz) are allowed, 7 (5.674 MHz)
    are refused by name although the bow alone (1 step per gap) is within the ceiling; 8 steps
    of a spacing that makes exactly 5 MHz are allowed (the ceiling is "at most")."""
    natural = 2 * 0.69 * 146.83 / 0.00025
    plan = build_plan(string="cello-D", beta=0.1, hairs=5, width=0.001, sample_rate=6 * natural, duration=1e-4)
    assert plan.sample_rate == pytest.approx(4.863e6, rel=1e-4)
    with pytest.raises(ParameterError) as e:
        build_plan(string="cello-D", beta=0.1, hairs=5, width=0.001, sample_rate=7 * natural, duration=1e-4)
    assert e.value.name == "sample_rate" and "at most 5e+06 Hz" in e.value.allowed
    # the ceiling itself is allowed: 2 hairs 0.32420064 mm apart, c / spacing = 625 kHz exactly, x 8 = 5 MHz
    edge = build_plan(string="cello-D", beta=0.1, hairs=2, width=0.00032420064, sample_rate=5e6, duration=1e-5)
    assert edge.sample_rate == 5e6


@pytest.mark.parametrize("beta, hairs, edge", [(0.002, 1, "1.38"), (0.005, 6, "-1.55")])
def test_a_bow_too_close_to_the_bridge_is_refused_with_the_distances(beta, hairs, edge):
    """Cello D at its default rate, one step c dt = 2 mm: the bridge side needs a delay of two
    samples, a round trip of 2 x_b / (c dt) >= 2, so the bow's edge at least 2 mm from the
    bridge. A point bow at beta 0.002 sits at 0.002 x 690 mm = 1.38 mm; six hairs over 10 mm at
    beta 0.005 put the near edge at 3.45 - 5 = -1.55 mm (beyond the bridge)."""
    with pytest.raises(ParameterError) as e:
        build_plan(string="cello-D", beta=beta, hairs=hairs, width=0.010, duration=1e-3)
    assert e.value.name == "beta" and e.value.value == beta
    assert e.value.allowed.startswith(f"puts the bow's bridge-side edge {edge} mm from the bridge; it must be at "
                                      "least 2 mm")


# cello D (f0 146.83 Hz, L 0.69 m): c = 2 L f0 = 202.6254 m/s, one step c / fs
CELLO_C = 2 * 0.69 * 146.83


def test_a_finger_side_too_short_for_the_loop_filter_is_refused_with_the_distances(tmp_path):
    """Cello D's stiffness spreads its loop filter (the finger side) over many samples: at
    20 kHz (one step c / fs = 10.13 mm) it needs more string than a point bow at beta 0.49 leaves,
    0.51 x 690 = 351.9 mm. The refusal names beta, that distance, the finger and the reason; the
    least distance it gives lies between the distance refused and the most any position leaves
    (690 mm less the bridge side's two samples, one step), and a bow one step further from the
    finger than it is accepted. The same through the command line: exit code 2, no traceback.
    The stated distance is not a sharp threshold: the filter's spread moves by a sample or two
    with the bow (its split of the loss with the bridge side), 10 mm at this rate."""
    step = CELLO_C / 20_000.0
    with pytest.raises(ParameterError) as e:
        build_plan(string="cello-D", hairs=1, beta=0.49, sample_rate=20_000.0, duration=1e-2)
    assert e.value.name == "beta" and e.value.value == 0.49
    head = "puts the bow's finger-side edge 352 mm from the finger; it must be at least "
    assert e.value.allowed.startswith(head)
    minimum_mm, why = e.value.allowed[len(head):].split(" mm", 1)
    assert why == (", the delay that this string's loop filter (its stiffness and damping) needs "
                   "(move the bow or narrow it)")
    assert 351.9 < float(minimum_mm) < 690.0 - step * 1e3
    beta_ok = 1.0 - (float(minimum_mm) * 1e-3 + step) / 0.69
    assert build_plan(string="cello-D", hairs=1, beta=beta_ok, sample_rate=20_000.0, duration=1e-2).finger[0].lag >= 1
    result = CliRunner().invoke(app, ["simulate", "--string", "cello-D", "--hairs", "1", "--beta", "0.49",
                                      "--sample-rate", "20000", "--duration", "0.01", "--out", str(tmp_path / "r.nc")])
    assert result.exit_code == 2 and "beta" in result.stderr and "finger-side edge 352 mm" in result.stderr
    assert "Traceback" not in result.output + result.stderr
    # a moving bow is checked at its largest beta: violin G from 0.12 to 0.02 with six hairs over
    # 6 mm (docs/validation.md) leaves 0.32 x 0.88 - 0.003 = 0.2786 m at beta 0.12
    with pytest.raises(ParameterError) as e:
        build_plan(string="violin-G", width=0.006, beta=Table((0.0, 1.0), (0.12, 0.02)), duration=1e-2)
    assert e.value.name == "beta" and e.value.value == 0.12
    assert e.value.allowed.startswith("puts the bow's finger-side edge 279 mm from the finger; it must be at least ")


@pytest.mark.parametrize("bridge_mm", [2.2, 3.2, 69.0])
def test_a_lossy_strings_loop_keeps_its_loss_with_the_bow_at_the_bridge(bridge_mm):
    """The bridge side has no refusal of its own: at its least delay (two samples, 2 mm at
    cello D's default rate) its loss pulse, which a lossy string would spread wider, is trimmed to
    fit, and the finger side makes up what the trimmed pulse lacks. A flexible string with
    1/Q = eta_F = 0.05 at every partial loses pi n / Q = 0.05 pi n Np per round trip at partial
    n (e^(-w_n / 2Q) over one period 1 / f0); the loop's kernels together give that within 1 %
    up to partial 50 (7.3 kHz) with the bow's edge 2.2 or 3.2 mm from the bridge, as at beta 0.1
    (69 mm)."""
    string = String(name="lossy", f0=146.83, length=0.69, impedance=0.55, inharmonicity=0.0,
                    damping=Damping(0.05, 0.0, 0.0))
    plan = build_plan(string=string, hairs=1, beta=bridge_mm * 1e-3 / 0.69, duration=1e-3)
    n = np.array([1, 2, 5, 10, 20, 50])
    omega_dt = 2 * np.pi * 146.83 * n / plan.sample_rate
    loss = plan.bridge[0].loss(omega_dt) + plan.finger[0].loss(omega_dt)
    np.testing.assert_allclose(loss, 0.05 * np.pi * n, rtol=0.01)


def test_a_sample_rate_too_low_for_any_bow_position_is_refused_by_name():
    """At 8 kHz cello D's loop filter needs more string on the finger side than the string has
    to give (the refusal is of the rate, not of beta): a point bow leaves at most 690 mm less
    the bridge side's two samples, one step c / fs = 202.6254 / 8000 = 25.33 mm: 664.7 mm."""
    with pytest.raises(ParameterError) as e:
        build_plan(string="cello-D", hairs=1, beta=0.3, sample_rate=8000.0, duration=1e-2)
    assert e.value.name == "sample_rate" and e.value.value == 8000.0
    assert e.value.allowed.startswith("is too low for this string's loop filter (its stiffness and damping): it needs ")
    needed = float(e.value.allowed.split("it needs ")[1].split(" mm")[0])
    assert needed > 665 and e.value.allowed.endswith(
        "mm of string between the bow and the finger, and no bow position leaves more than 665 mm (raise the sample rate)")


def _fast_torsion_string():
    """Cello D without stiffness and with torsional waves 20 times faster than transverse."""
    return String(name="fast-torsion", f0=146.83, length=0.69, impedance=0.55, inharmonicity=0.0,
                  damping=Damping(4e-4, 0.245, 0.0), torsion=Torsion(speed_ratio=20.0, impedance=1.8, q=30.0))


def test_a_torsional_loop_too_short_for_its_kernels_is_refused_by_its_sample_rate():
    """The torsional loop 2 L / c_t is fs / (f0 c_t / c) steps: 8000 / (146.83 x 20) = 2.724 at
    8 kHz. Its bridge side takes at least two samples, so two are left to its finger side only
    once the loop is four steps: a still bow needs fs >= 4 f0 c_t / c = 4 x 146.83 x 20 =
    11746.4 Hz, wherever it is. A moving bow from beta 0.1 to 0.2 adds one step to each side
    (its reads) and its travel, 0.1 of the loop, to the finger side's share: the side reaches two
    steps at fs = 6 / 0.9 x f0 c_t / c = 19577.3 Hz (the bridge side's two samples and both reads,
    2 + 2 + 1 + 1 = 6 steps, in the 0.9 of the loop that the travel leaves)."""
    string = _fast_torsion_string()
    with pytest.raises(ParameterError) as e:
        build_plan(string=string, hairs=1, beta=0.3, sample_rate=8000.0, duration=1e-2)
    assert e.value.name == "sample_rate" and e.value.value == 8000.0
    assert e.value.allowed == ("gives the torsional waves (c_t = 20 c) a round trip 2 L / c_t of 2.72 steps, 0.724 of "
                               "them between the bow and the finger, which needs at least 2: the sample rate must be "
                               "at least 11746.4 Hz")
    for beta in (0.05, 0.45):
        assert len(build_plan(string=string, hairs=1, beta=beta, sample_rate=11747.0, duration=1e-2).finger) == 2
    sweep = Table((0.0, 0.01), (0.1, 0.2))
    with pytest.raises(ParameterError) as e:
        build_plan(string=string, hairs=1, beta=sweep, sample_rate=19500.0, duration=1e-2)
    assert e.value.name == "sample_rate" and e.value.allowed.endswith("must be at least 19577.3 Hz")
    assert build_plan(string=string, hairs=1, beta=sweep, sample_rate=19600.0, duration=1e-2).travel is not None


def test_make_plan_names_its_own_refusals():
    """make_plan checks what the library hands it, not only what simulate's arguments let
    through: a six-hair bow's sample rate that is not a number (the rate is then k c / spacing),
    a duration of 0 (the range (0, 3600] s, not the step count), and a point bow given a tilt
    slope that moves; a point bow's slope held at 0 is no tilt and runs."""
    string, bow_motion = preset("cello-D"), Gesture(speed=Constant(0.05), force=Constant(0.5))
    friction = friction_curve()
    with pytest.raises(ParameterError) as e:
        make_plan(string, Bow(beta=0.1, hairs=6), bow_motion, friction, sample_rate=float("nan"))
    assert e.value.name == "sample_rate" and e.value.allowed == "must be a finite number"
    with pytest.raises(ParameterError) as e:
        make_plan(string, Bow(beta=0.1, hairs=6), bow_motion, friction, duration=0.0)
    assert e.value.name == "duration" and e.value.allowed == "must lie in (0, 3600] s"
    with pytest.raises(ParameterError) as e:
        build_plan(hairs=1, tilt=Table((0.0, 0.01), (0.0, 0.5)), duration=0.01)
    assert e.value.name == "tilt" and e.value.allowed == "a point bow (hairs 1) has no tilt; its slope must stay 0"
    still = Gesture(speed=Constant(0.05), force=Constant(0.5), tilt=Constant(0.0))
    assert make_plan(string, Bow(beta=0.1, hairs=1), still, friction, duration=0.01).bow.hairs == 1


def test_a_runs_per_point_outputs_are_stored_as_documented():
    """docs/model.md, "Outputs": the per-point velocity and friction force as float32, the
    stick/slip state as int8 (half the memory and file size of float64 for the two series)."""
    dataset = simulate(hairs=6, duration=0.005).dataset
    assert (dataset["velocity"].dtype, dataset["friction_force"].dtype, dataset["state"].dtype) == (
        np.float32, np.float32, np.int8)


def test_the_shortest_run_is_sixteen_steps():
    """A point bow at 16 kHz: 1 ms is 16 steps, the shortest run; 0.9375 ms (15 steps) is
    refused by name with the shortest duration, 16 / 16 kHz = 0.001 s."""
    assert build_plan(string="cello-D", hairs=1, sample_rate=16_000.0, duration=1e-3).n_steps == 16
    with pytest.raises(ParameterError) as e:
        build_plan(string="cello-D", hairs=1, sample_rate=16_000.0, duration=0.9375e-3)
    assert e.value.name == "duration" and "at least 16 (0.001 s)" in e.value.allowed


@pytest.mark.parametrize("decimate", [0, -3, 1.5, True, "2"])
def test_a_record_step_that_is_not_a_whole_number_of_steps_is_refused(decimate):
    """The per-point record keeps every ``decimate``-th step: 0, negative, fractional, boolean
    and text values are refused by name, by simulate's arguments and by make_plan itself (the
    way in for a caller holding the model objects)."""
    from bowedstring.plan import make_plan

    with pytest.raises(ParameterError) as e:
        build_plan(string="cello-D", hairs=1, duration=1e-3, decimate=decimate)
    assert e.value.name == "decimate" and e.value.allowed.endswith("a whole number >= 1")
    p = build_plan(string="cello-D", hairs=1, duration=1e-3)
    with pytest.raises(ParameterError) as e:
        make_plan(p.string, p.bow, p.motion, p.friction, duration=1e-3, decimate=decimate)
    assert e.value.name == "decimate" and e.value.allowed == "must be a whole number >= 1"

def _guettler(out, *extra):
    args = ["guettler", "--forces", "0.2:0.4:2", "--accelerations", "1", "--hairs", "1", "--duration", "0.08",
            "--friction", "enhanced-thermal", "--workers", "1", "--quiet", "--out", str(out), *extra]
    return CliRunner().invoke(app, args)


@pytest.fixture(scope="module")
def thermal_store(tmp_path_factory):
    out = tmp_path_factory.mktemp("resume") / "g.zarr"
    result = _guettler(out, "--kappa", "0.85")
    assert result.exit_code == 0, result.output
    return out


@pytest.mark.parametrize("changed", [
    ["--kappa", "1.0"], ["--rosin", "rod"], ["--ambient", "30"], ["--string", "cello-A"], ["--beta", "0.15"],
    ["--hairs", "2"], ["--speed", "0.1"],
])
def test_resume_refused_for_any_changed_option(thermal_store, changed):
    before = sorted((p.relative_to(thermal_store), p.stat().st_mtime_ns) for p in thermal_store.rglob("*"))
    result = _guettler(thermal_store, "--kappa", "0.85", *changed)
    if changed[0] == "--kappa":                  # the later --kappa wins
        result = _guettler(thermal_store, *changed)
    assert result.exit_code == 2 and "holds a different sweep" in result.output, (changed, result.output)
    assert sorted((p.relative_to(thermal_store), p.stat().st_mtime_ns) for p in thermal_store.rglob("*")) == before


def test_resume_accepted_with_the_same_options(thermal_store):
    result = _guettler(thermal_store, "--kappa", "0.85")
    assert result.exit_code == 0, result.output


def _mu_by_hand(kind, s):
    """The three term kinds of friction/curve.py written out: exponential 0.4 e^(-s/0.01),
    hyperbolic 0.85 * 0.025 / (0.025 + s), power 0.3 (s + 0.02)^(-0.5), each on mu_inf 0.35."""
    if kind == "exponential":
        return 0.35 + 0.4 * np.exp(-s / 0.01)
    if kind == "hyperbolic":
        return 0.35 + 0.85 * 0.025 / (0.025 + s)
    return 0.35 + 0.3 * (s + 0.02) ** -0.5


@pytest.mark.parametrize("kind, term", [("exponential", (0.4, 0.01, 0.0)), ("hyperbolic", (0.85, 0.025, 0.0)),
                                        ("power", (0.3, 0.02, 0.5))])
def test_packed_curve_the_kernel_reads_matches_the_law(kind, term):
    """The kernel's own evaluation (its table of cubics where there is one, the terms beyond)
    of the packed curve gives mu and its slope at every speed, checked against the law by hand."""
    from bowedstring.engines.numba.friction_rate import curve_mu, curve_params
    from bowedstring.friction import RateCurve

    law = RateCurve("test", 0.35, ((kind, *term),))
    params = curve_params(law)
    speeds = np.concatenate([np.linspace(0.0, 0.2, 2001), [0.5, 1.0, 3.0, 10.0]])
    mu = np.array([curve_mu(params, s)[0] for s in speeds])
    slope = np.array([curve_mu(params, s)[1] for s in speeds])
    np.testing.assert_allclose(mu, _mu_by_hand(kind, speeds), rtol=0, atol=1e-12)
    h = 1e-7
    numeric = (_mu_by_hand(kind, speeds + h) - _mu_by_hand(kind, np.maximum(speeds - h, 0.0))) / (
        speeds + h - np.maximum(speeds - h, 0.0))
    np.testing.assert_allclose(slope, numeric, rtol=1e-4, atol=1e-6)


@pytest.mark.parametrize("weights, expected", [
    ((0, 1, 2), [0.0, 1.0, 2.0]),               # a zero weight is a hair off the string: allowed
    ((0.25, 0.25, 0.25), [1.0, 1.0, 1.0]),       # weights summing to less than 1 are rescaled
])
def test_user_weights_are_rescaled_to_mean_one(weights, expected):
    np.testing.assert_allclose(Bow(0.1, 3, 0.010, weights).weights, expected, atol=1e-15)


@pytest.mark.parametrize("weights", [(1, -1, 1), (0, 0, 0), (1, np.nan, 1), (1, 2), ("a", "b", "c"), ("1", "2", "3"),
                                     ((1, 1, 1), (1, 1, 1))])
def test_bad_user_weights_are_refused(weights):
    with pytest.raises(ParameterError, match="tilt"):
        Bow(0.1, 3, 0.010, weights)


def test_bow_describes_itself():
    described = Bow(0.1, 6, 0.010, "correct").describe()
    np.testing.assert_allclose(described.pop("weights"), [0.0, 0.4, 0.8, 1.2, 1.6, 2.0], atol=1e-15)
    assert described == {"beta": 0.1, "hairs": 6, "width_m": 0.010, "tilt": "correct"}
    assert Bow(0.1, 1, 0.010).describe()["width_m"] == 0.0            # a point bow has no width
    assert Bow(0.1, 1, 0.0).positions(1.0) == pytest.approx([0.1])    # and needs none
    assert Bow(0.1, 2, 0.004).describe()["width_m"] == 0.004
    user = Bow(0.1, 2, 0.004, (1, 3))
    assert user.describe()["tilt"] == "user" and user.tilt == (0.5, 1.5)
    np.testing.assert_allclose(Bow(0.1, 2, 0.004).positions(1.0), [0.098, 0.102], atol=1e-15)
    np.testing.assert_allclose(Bow(0.1, 1, 0.004).positions(1.0), [0.1], atol=1e-15)


# --- the ideal string -------------------------------------------------------------------------
def test_idealised_string_has_the_asked_q_at_every_partial():
    # no stiffness, no torsion, uniform damping at the fundamental's rate eta_A / 2 = pi f0 / Q1:
    # f_n = n f0 and Q_n = n Q1
    from bowedstring.strings import preset

    ideal = preset("cello-D").idealised(q1=500.0)
    assert ideal.torsion is None and ideal.inharmonicity == 0.0
    np.testing.assert_allclose(ideal.partial_q([1, 2, 7]), [500.0, 1000.0, 3500.0], rtol=1e-12)
    np.testing.assert_allclose(ideal.partial_frequencies([1, 3]), [146.83, 440.49], rtol=1e-12)


# --- the periodicity threshold, on a signal whose periodicity is known by construction ----------
@pytest.mark.parametrize("share, regime", [(0.7, "raucous"), (0.95, "helmholtz")])
def test_periodicity_threshold_on_a_built_signal(share, regime):
    """A five-harmonic sawtooth at f0 plus a sum of 400 sines at random frequencies (0.5-5.5 f0,
    below the analysis' 10 f0 low-pass): its autocorrelation at the period is the sawtooth's share
    of the power, ``share``. The regimes' criterion calls a motion periodic from 0.9 (docs/analysis.md):
    0.7 is raucous motion, 0.95 Helmholtz motion."""
    from bowedstring.analysis.recording import analyze_recording

    fs, f0 = 48000.0, 146.83
    t = np.arange(48000) / fs
    n = np.arange(1, 6)[:, None]
    periodic = (np.sin(2 * np.pi * f0 * n * t) / n).sum(axis=0)
    rng = np.random.default_rng(1)
    freqs, phases = rng.uniform(0.5 * f0, 5.5 * f0, 400)[:, None], rng.uniform(0, 2 * np.pi, 400)[:, None]
    noise = np.sin(2 * np.pi * freqs * t + phases).sum(axis=0)
    noise *= np.sqrt(np.mean(periodic**2) * (1 - share) / share / np.mean(noise**2))
    a = analyze_recording(periodic + noise, fs, f0)
    assert a.periodicity == pytest.approx(share, abs=0.03)
    assert a.regime == regime


# --- the bow: every named tilt, at the hair counts where a slip would show ----------------------
@pytest.mark.parametrize("tilt, hairs, expected", [
    ("flat", 6, [1.0] * 6), ("flat", 1, [1.0]),
    ("correct", 2, [0.0, 2.0]), ("incorrect", 2, [2.0, 0.0]),       # two hairs: the ramp's end points
    ("correct", 3, [0.0, 1.0, 2.0]),
])
def test_tilt_weights_by_hand(tilt, hairs, expected):
    np.testing.assert_allclose(Bow(0.1, hairs, 0.010, tilt).weights, expected, atol=1e-15)


@pytest.mark.parametrize("kwargs, name, allowed", [
    (dict(beta=0.5), "beta", "(0, 0.5)"), (dict(beta=0.0), "beta", "(0, 0.5)"), (dict(beta=-0.1), "beta", "(0, 0.5)"),
    (dict(beta=0.1, hairs=0), "hairs", "whole number >= 1"), (dict(beta=0.1, hairs=2.0), "hairs", "whole number >= 1"),
    (dict(beta=0.1, hairs=True), "hairs", "whole number >= 1"),
    (dict(beta=0.1, hairs=2, width=0.0), "width", "(0, inf) m (hairs > 1 needs a width)"), (dict(beta=0.1, hairs=1, width=np.nan), "width", "finite"),
    (dict(beta=0.1, hairs=1, tilt="correct"), "tilt", "no tilt"), (dict(beta=0.1, hairs=6, tilt="steep"), "tilt", "known"),
    (dict(beta=0.1, hairs=3, tilt=(1, 2)), "tilt", "3 numbers, got 2"),
    (dict(beta=0.1, hairs=3, tilt=((1, 1, 1),)), "tilt", "flat list of 3 numbers"),
    (dict(beta=0.1, hairs=3, tilt=(1, -1, 1)), "tilt", ">= 0"), (dict(beta=0.1, hairs=3, tilt=("1", 2, 3)), "tilt", "3 numbers"),
])
def test_bad_bow_names_the_parameter_value_and_range(kwargs, name, allowed):
    """A refused bow names the parameter, shows the value given and the allowed range."""
    with pytest.raises(ParameterError) as caught:
        Bow(**kwargs)
    assert caught.value.name == name and allowed in caught.value.allowed, str(caught.value)
    value = kwargs["tilt"] if name == "tilt" else kwargs.get(name, kwargs.get("beta"))
    assert caught.value.value is value or caught.value.value == value, str(caught.value)


# --- thermal friction: the heat balance's steady state, worked by hand --------------------------
# Contact constants (docs/friction-thermal.md 2.5): rho 1070 kg/m^3, c 1500 J/(kg K), k 0.15 W/(m K),
# a 1 mm, delta 4 um: effusivity e = sqrt(k rho c) = 490.663, C = rho c delta = 6.42 J/(m^2 K),
# conveyor C / (pi a) = 2043.55, wash-out length l = 8 a / 3 = 2.6667 mm. Steady sliding at v
# (Woodhouse & Galluzzo 2025 eq. 5): p_cal mu_ss(v) v = (C v / (pi a) + e sqrt(v / l)) T_ss.
def _steady_temperature_by_hand(p_cal, mu, v):
    return p_cal * mu * v / (2043.549469 * v + 490.662817 * math.sqrt(v / 2.6666667e-3))


@pytest.mark.parametrize("speed, rel", [(0.01, 1e-3), (0.1, 1e-3), (1.0, 4e-3)])
def test_steady_temperature_is_the_heat_balance(speed, rel):
    """At a 10 us step the kernel's discrete heat model (diffusion modes, wash-out per step) gives
    the continuous steady state within a few 1e-4: at 0.1 m/s the enhanced law's 34.71 K
    (p_cal 2.3116 MPa, mu_ss 0.2 (v + 0.011)^-0.4) and the original's 62.98 K (p_cal 3.92 MPa,
    the friction curve)."""
    from bowedstring.friction.thermal import enhanced_thermal, thermal

    enhanced = _steady_temperature_by_hand(2.3116e6, 0.2 * (speed + 0.011) ** -0.4, speed)
    original = _steady_temperature_by_hand(3.92e6, 0.35 + 0.4 * math.exp(-speed / 0.01) + 0.45 * math.exp(-speed / 0.1), speed)
    assert float(enhanced_thermal().steady_temperature(speed, 1e-5)) == pytest.approx(enhanced, rel=rel)
    assert float(thermal().steady_temperature(speed, 1e-5)) == pytest.approx(original, rel=rel)


def test_thermal_laws_constants_by_hand():
    """The cello bow's velocity factor h(v) = 0.5 (v + 0.27)^-0.4 and the rod's 0.37 (v + 0.35)^-0.4
    (Woodhouse & Galluzzo 2025); the crossing temperature T0 = 26.2 K where h(v) = mu_ss(v), the
    value the yield scale was fitted to."""
    from bowedstring.friction import Contact, enhanced_thermal

    bow, rod = enhanced_thermal("bow"), enhanced_thermal("rod")
    np.testing.assert_allclose(bow.velocity_factor.mu([0.0, 0.05]), [0.5 * 0.27**-0.4, 0.5 * 0.32**-0.4], rtol=1e-12)
    np.testing.assert_allclose(rod.velocity_factor.mu([0.0, 0.05]), [0.37 * 0.35**-0.4, 0.37 * 0.40**-0.4], rtol=1e-12)
    assert bow.steady.mu(0.0) == pytest.approx(0.2 * 0.011**-0.4, rel=1e-12)              # 1.2149
    assert bow.crossing_temperature(1e-5) == pytest.approx(26.2, abs=0.05)
    c = Contact()
    assert (c.effusivity, c.heat_capacity, c.conveyor, c.washout_length) == pytest.approx(
        (490.662817, 6.42, 2043.549469, 2.6666667e-3), rel=1e-7)
    assert bow.kappa == 1.0 and bow.ambient == 20.0 and bow.describe()["rosin"] == "bow"


# --- start conditions: ideal Helmholtz motion and the impulse, by hand -------------------------
def _ideal_string():
    # the cello-D string's f0 [Hz], length [m] and Z0 [kg/s] without stiffness, uniform Q1 1000
    from bowedstring.strings import Damping, String

    return String("ideal", 146.83, 0.69, 0.55, 0.0, Damping(0.0, 2 * math.pi * 146.83 / 1000.0, 0.0))


@pytest.mark.parametrize("beta", [0.1, 0.137])
def test_helmholtz_start_is_ideal_helmholtz_motion(beta):
    """The string starts in ideal Helmholtz motion (Euphonics 9.2) with the corner half a period
    from the middle of the bow's slip: the bow point sticks at v_b = 50 mm/s, slips from
    (1 - beta) T / 2 to (1 + beta) T / 2 (T = 690.0 steps at 101.3 kHz: 310.5 and 379.5 steps at
    beta 0.1), and the bridge force rises at the sawtooth's slope (2 Z0 v_b / beta) / T, 0.55 N /
    690.0 steps = 7.971e-4 N per step at beta 0.1, from the static bridge force of the constant
    friction force f0 = mu(v_b / beta) F of Helmholtz motion: the bridge takes (1 - beta) f0,
    mu(0.5 m/s) = 0.35 + 0.4 e^-50 + 0.45 e^-5 = 0.353032 at beta 0.1 and mu(0.365 m/s) = 0.35 +
    0.45 e^-3.6496 = 0.361700 at beta 0.137 (Smith & Woodhouse 2000's curve, by hand)."""
    import bowedstring as bs

    run = bs.simulate(string=_ideal_string(), beta=beta, force=0.3, speed=0.05, hairs=1, duration=0.008, record="all")
    period = run.sample_rate / 146.83                                   # steps
    state, velocity = run.dataset["state"].values[:, 0], run.dataset["velocity"].values[:, 0]
    slipping = np.flatnonzero(state != 0)
    first, last = slipping[0], slipping[slipping < slipping[0] + period / 2][-1] + 1
    assert first == pytest.approx((1 - beta) * period / 2, abs=2.0)        # the bow between grid points
    assert last == pytest.approx((1 + beta) * period / 2, abs=2.0)
    np.testing.assert_allclose(velocity[:first], 0.05, rtol=1e-6)
    k = np.arange(100)
    # exact until the first waves have crossed the loss filters (34 steps), then within Q1 1000's loss
    static = (1 - beta) * 0.3 * {0.1: 0.353032, 0.137: 0.361700}[beta]
    np.testing.assert_allclose(run.bridge_force[:100], static + k * 2 * 0.55 * 0.05 / beta / period, rtol=1e-3,
                               atol=1e-12)


def test_impulse_start_gives_the_bridge_the_impulse():
    """A force impulse of 1 mN s at the bow point (beta 0.1) of the string at rest, no bow force:
    half of it travels to the bridge as a velocity pulse, arrives x_b / c = 34.5 steps later, and
    the rigid bridge reflecting it takes the whole impulse, 1e-3 N s."""
    import bowedstring as bs

    run = bs.simulate(string=_ideal_string(), beta=0.1, force=0.0, hairs=1, start="impulse", duration=0.007,
                      record="bridge")
    force = run.bridge_force
    first = np.flatnonzero(np.abs(force) > 1e-6)[0]
    assert first == pytest.approx(0.1 * 0.69 / (2 * 0.69 * 146.83) * run.sample_rate, abs=1.5)
    half = int(0.5 * run.sample_rate / 146.83)
    pulse = force[:half]                                               # before the far side's pulse
    assert pulse.sum() / run.sample_rate == pytest.approx(1e-3, rel=1e-6)
    # the other half left towards the finger, came back inverted (2 L - x_b) / c = 0.95 T later:
    # -1e-3 N s less Q1 1000's loss over 0.95 periods, exp(-0.95 pi / 1000) = 0.9970
    far = force[half:int(run.sample_rate / 146.83)].sum() / run.sample_rate     # before the near pulse's return
    assert far == pytest.approx(-1e-3 * math.exp(-0.95 * math.pi / 1000.0), rel=1e-3)


def test_six_hair_impulse_is_given_at_the_middle_point():
    """Six hairs over 10 mm at beta 0.1 (points at 64, 66, ..., 74 mm): the impulse goes to point
    N // 2 = 3 at 70 mm, 1 mm beyond the bow centre, so its pulse reaches the bridge
    1 mm / c = 0.4936 steps (at 101.3 kHz) after the point bow's at the centre."""
    import bowedstring as bs

    def centroid(hairs):
        run = bs.simulate(string=_ideal_string(), beta=0.1, force=0.0, hairs=hairs, start="impulse",
                          duration=0.004, record="bridge")
        pulse = run.bridge_force[: int(0.5 * run.sample_rate / 146.83)]
        assert pulse.sum() / run.sample_rate == pytest.approx(1e-3, rel=1e-4)
        return np.sum(np.arange(pulse.size) * pulse) / pulse.sum(), run.sample_rate

    (six, fs), (one, _) = centroid(6), centroid(1)
    assert six - one == pytest.approx(0.001 / (2 * 0.69 * 146.83) * fs, abs=0.05)


def test_six_hair_helmholtz_start_moves_every_point_at_its_own_speed():
    """Ideal Helmholtz motion (Euphonics 9.2) for v_b 50 mm/s at the bow centre beta 0.1 moves the
    string at V x / L, V = v_b / beta = 0.5 m/s, until the corner passes; with no bow force nothing
    holds the six points (64 ... 74 mm) at v_b, so each moves at its own 0.5 x / 0.69 (46.4 to
    53.6 mm/s) for the first 300 steps (the corner reaches them after (1 - x / L) T / 2 = 308 to
    313 steps), within 1 % (Q1 1000's loss: measured 0.4 %), and the bridge force rises at the
    slope 2 Z0 V / T, 0.55 N / 690.0 steps."""
    import bowedstring as bs

    run = bs.simulate(string=_ideal_string(), beta=0.1, force=0.0, speed=0.05, hairs=6, duration=0.004, record="all")
    x = np.array([0.064, 0.066, 0.068, 0.070, 0.072, 0.074])
    np.testing.assert_allclose(run.dataset["velocity"].values[:300], np.tile(0.5 * x / 0.69, (300, 1)), rtol=1e-2)
    k = np.arange(300)
    np.testing.assert_allclose(run.bridge_force[:300], k * 0.55 / 690.0, rtol=0, atol=2e-3 * 0.55)


def test_moving_bow_starts_in_the_same_helmholtz_motion():
    """A bow that starts at beta 0.1 and moves towards the finger starts as the still bow does: its
    moving delay lines hold the same past, so the bridge force rises from 0 at 0.55 N / 690.0 steps
    (the point bow at 50 mm/s, as above) until the bow's first moved waves arrive (34 steps)."""
    import bowedstring as bs
    from bowedstring.motion import Table

    run = bs.simulate(string=_ideal_string(), beta=Table((0.0, 0.01), (0.1, 0.12), smooth=True), force=0.0,
                      speed=0.05, hairs=1, duration=0.002, record="bridge")
    k = np.arange(30)
    np.testing.assert_allclose(run.bridge_force[:30], k * 0.55 / 690.0, rtol=0, atol=1e-3 * 0.55)


@pytest.mark.parametrize("law, at_rest", [("thermal", 1.2), ("enhanced-thermal", 0.2 * 0.011**-0.4 / (0.5 * 0.27**-0.4))])
def test_calibration_table_spans_the_steady_temperatures(law, at_rest):
    """The mu(T) (or KY(T)) table runs from T = 0, where it holds the static value (the original
    law's mu_s 1.2; the enhanced law's KY = mu_ss(0) / h(0) = 1.2149 / 0.8442 = 1.4392), to the
    hottest steady sliding, where it holds mu_ss / h at that speed."""
    from bowedstring.friction import friction_model
    from bowedstring.friction.thermal import SPEEDS, TABLE_POINTS

    model, dt = friction_model(law), 1e-5
    step, table = model.calibration(dt)
    t_ss = model.steady_temperature(SPEEDS, dt)
    hottest = int(np.argmax(t_ss))
    assert table.size == TABLE_POINTS and table[0] == pytest.approx(at_rest, rel=1e-12)
    assert step * (TABLE_POINTS - 1) == pytest.approx(t_ss[hottest], rel=1e-12)
    h = model.velocity_factor
    top = model.steady.mu(SPEEDS[hottest]) / (1.0 if h is None else h.mu(SPEEDS[hottest]))
    assert table[-1] == pytest.approx(float(top), rel=1e-12)


@pytest.mark.parametrize("name", ["density", "specific_heat", "conductivity", "radius", "layer", "yield_scale"])
@pytest.mark.parametrize("value", [0.0, -1.0])
def test_contact_constants_must_be_positive(name, value):
    from bowedstring.friction import Contact

    with pytest.raises(ParameterError) as caught:
        Contact(**{name: value})
    assert caught.value.name == f"contact.{name}" and caught.value.value == value and "(0, inf)" in caught.value.allowed


def test_thermal_laws_describe_their_steady_curve():
    from bowedstring.friction.thermal import enhanced_thermal, thermal

    enhanced = enhanced_thermal().describe()
    assert enhanced["steady_curve"] == "wg25-steady"
    assert enhanced["steady_terms"] == repr((("power", 0.2, 0.011, 0.4),))
    assert thermal().describe()["steady_curve"] == "friction-curve"


def _refused(make):
    with pytest.raises(ParameterError) as caught:
        make()
    return caught.value


@pytest.mark.parametrize("term, name, value, allowed", [
    (("cubic", 1.0, 1.0, 0.0), "c term", "cubic", "known: exponential, hyperbolic, power"),
    (("exponential", -1.0, 1.0, 0.0), "c exponential amplitude", -1.0, "[0, inf)"),
    (("exponential", 1.0, 0.0, 0.0), "c exponential velocity", 0.0, "(0, inf) m/s"),
    (("power", 1.0, 1.0, -0.5), "c power exponent", -0.5, "[0, inf)"),
])
def test_bad_rate_curve_terms_are_named(term, name, value, allowed):
    from bowedstring.friction import RateCurve

    e = _refused(lambda: RateCurve("c", 0.35, (term,)))
    assert (e.name, e.value) == (name, value) and allowed in e.allowed, str(e)
    e = _refused(lambda: RateCurve("c", -0.1, ()))
    assert (e.name, e.value) == ("c.mu_inf", -0.1) and "[0, inf)" in e.allowed


def test_bad_friction_options_are_named():
    from bowedstring.friction import friction_curve, friction_model
    from bowedstring.friction.thermal import thermal

    e = _refused(lambda: friction_model(friction_curve(), kappa=1.0))
    assert (e.name, e.value) == ("friction options", {"kappa": 1.0}) and "given by name" in e.allowed
    e = _refused(lambda: friction_model("friction-curve", kappa=1.0))
    assert (e.name, e.value, e.allowed) == ("kappa", 1.0, "applies to friction thermal or enhanced-thermal only; "
                                                         "friction friction-curve takes: mu_d, terms")
    e = _refused(lambda: friction_model("thermal", colour=1))
    assert (e.name, e.allowed) == ("colour", "is not a friction option; friction thermal takes: kappa, ambient")
    e = _refused(lambda: thermal(ambient=-273.15))                     # absolute zero itself is refused
    assert (e.name, e.value) == ("ambient", -273.15) and "(-273.15, inf)" in e.allowed


@pytest.mark.parametrize("decay_times, expected", [(1.0, 2.2), (0.5, 2.2), (2.0, 4.4)])
def test_resolved_duration_by_hand(decay_times, expected):
    """Q1 1000 at f0 146.83 Hz: the fundamental's decay time tau1 = Q1 / (pi f0) = 2.1679 s, plus the
    2 settling periods (13.6 ms) left out of the trend, rounded up to 0.1 s: 2.2 s; two decay times
    4.349 s -> 4.4 s; fewer than one is one."""
    from bowedstring.analysis.result import resolved_duration

    assert resolved_duration(1000.0, 146.83, decay_times) == pytest.approx(expected, abs=1e-12)


def test_presets_keep_their_torsion():
    # cello-D (presets/strings.toml): c_t / c 5.2, Z_t 1.8 kg/s (Serafin, Smith & Woodhouse 1999), Q_t 30
    from bowedstring.strings import Torsion, preset

    assert preset("cello-D").torsion == Torsion(5.2, 1.8, 30.0)
    e = _refused(lambda: Torsion(1.0, 1.8, 30.0))           # torsional waves are faster than transverse ones
    assert (e.name, e.value) == ("torsion.speed_ratio", 1.0) and "(1, inf)" in e.allowed


def test_measured_damping_extrapolates_as_f_squared_and_describes_itself():
    """Above a measured Q table 1/Q follows f^2 (the bending-loss term of Woodhouse's law while
    B' n^2 << 1): from 3 octaves past the table's end on, doubling f multiplies 1/Q by 4."""
    from bowedstring.strings import MeasuredDamping

    table = MeasuredDamping((100.0, 200.0, 400.0), (1000.0, 800.0, 500.0))
    w = 2 * np.pi * np.array([400.0 * 16, 400.0 * 32])
    ratio = table.inverse_q(w[1]) / table.inverse_q(w[0])
    assert ratio == pytest.approx(4.0, rel=0.02)
    assert table.describe()["damping_table_hz"] == [100.0, 200.0, 400.0]
    assert table.describe()["damping_table_q"] == [1000.0, 800.0, 500.0]


def test_memory_estimate_counts_a_moving_bows_series_by_hand():
    """Bytes per step of a run held in memory (stream.estimate), counted by hand: bow speed, bow
    force, bridge force and time as float64 (4 x 8 = 32) plus one hair's record row (velocity and
    friction float32, state int8: 9); a moving bow adds its beta (8) and the three delay series of
    its travel (plan.Travel: 3 x 8), 32 bytes more."""
    from bowedstring.motion import Table
    from bowedstring.run import build_plan
    from bowedstring.stream import estimate

    still = build_plan(beta=0.1, hairs=1, force=0.2, duration=0.05)
    moving = build_plan(beta=Table((0.0, 0.05), (0.12, 0.1)), hairs=1, force=0.2, duration=0.05)
    assert estimate(still).step_bytes == 32 + 9
    assert estimate(moving).step_bytes == 32 + 9 + 8 + 3 * 8
