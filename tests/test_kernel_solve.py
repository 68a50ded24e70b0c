"""The numba kernel's coupled friction solve (engines/numba/kernel.solve_contacts) against the
equations it solves, checked here with the friction model's own mu (friction/curve.py), not
the kernel's: every point on its branch of the law to rounding, the slipping ones at the stable
(outer) root, whatever the warm start. Its shortcuts (the warm start moved along the branch,
the last Newton step taken to first order) change the rounding only: against the kernel before
them (de00798), the bridge force agreed to 1e-14 of its peak over 0.1 s on eight of nine cells,
the raucous enhanced-thermal one diverging chaotically from 0.7 ms on
(benchmarks/kernel_agreement.py; benchmarks/RESULTS.md)."""

import numpy as np
import pytest

from bowedstring.engines.numba import kernel
from bowedstring.engines.numba.friction_rate import pack
from bowedstring.friction.curve import friction_curve, hyperbolic

Y_T = 0.5 / 1.8                 # torsional admittance of cello-D [s/kg] (impedances 0.55, 1.8 kg/s)
Y = 0.5 / 0.55 + Y_T            # the point admittance
N_PTS = 6


def cases(seed=3, count=300):
    """(u, loads, previous states, warm-start rows) drawn over the bowing range: velocity
    mismatches to +-0.4 m/s, loads 1 mN-1 N per point, any previous branches."""
    rng = np.random.default_rng(seed)
    for _ in range(count):
        u = rng.uniform(-0.4, 0.4) + rng.normal(0.0, 0.02, N_PTS)
        loads = 10.0 ** rng.uniform(-3.0, 0.0) * rng.uniform(0.5, 1.5, N_PTS)
        yield u, loads, rng.integers(-1, 2, N_PTS).astype(np.int8), rng


def solve(law, u, loads, previous, rng, guesses):
    """solve_contacts on these inputs from S = 0, with the points' warm-start rows drawn from
    ``rng`` (``guesses``) or empty; returns (S, forces, states)."""
    params = pack(law, 1e-5)
    contacts = np.zeros((kernel.C_NORMAL + 1, N_PTS))
    contacts[kernel.C_U], contacts[kernel.C_LOAD], contacts[kernel.C_NORMAL] = u, loads, loads
    contacts[kernel.C_CAP] = params.mu_s * loads
    if guesses:
        contacts[kernel.C_SPEED] = rng.uniform(0.0, 0.5, N_PTS)
        contacts[kernel.C_AT] = rng.uniform(-0.5, 0.5, N_PTS)
        contacts[kernel.C_SLOPE] = rng.uniform(0.0, 5.0, N_PTS)
    state = previous.copy()
    total = kernel.solve_contacts(params, Y, Y_T, state, contacts)
    return total, contacts[kernel.C_FORCE].copy(), state


@pytest.mark.parametrize("law", [friction_curve(), hyperbolic()], ids=["friction-curve", "hyperbolic"])
def test_every_point_is_on_the_law_to_rounding(law):
    """S = sum f; a sticking point moves with the bow (to rounding of u) within its sticking
    limit; a slipping one slides at s = |v - v_bow| > 0 against the bow with |f| = mu(s) F at a
    root where the load line crosses the curve from below (1 + y F mu'(s) > 0: the stable one)."""
    for u, loads, previous, rng in cases():
        total, f, state = solve(law, u, loads, previous, rng, guesses=False)
        assert total == pytest.approx(f.sum(), rel=1e-14, abs=1e-15 * np.abs(f).sum())
        v = u + Y * f + Y_T * total                 # each point's velocity relative to the bow
        scale = np.abs(u).max() + Y * np.abs(f).max()
        for i in range(N_PTS):
            if state[i] == 0:
                assert abs(v[i]) <= 1e-14 * scale
                assert abs(f[i]) <= law.mu_static * loads[i] * (1.0 + 1e-13)
            else:
                s = -state[i] * v[i]
                assert s > 0.0
                assert state[i] * f[i] == pytest.approx(float(law.mu(s)) * loads[i], rel=1e-12)
                assert 1.0 + Y * loads[i] * float(law.slope(s)) > 0.0


def test_the_warm_start_changes_only_the_rounding():
    """Any warm start of the points' roots (sliding speeds, the u they were found at, slopes)
    gives the same branches and the same forces to 1e-12 of the largest. (The start of S, the
    last two steps' S, may pick other branches where the whole bow's hysteresis rule has more
    than one outcome, as before these shortcuts.)"""
    law = friction_curve()
    for u, loads, previous, rng in cases(seed=5):
        want_total, want_f, want_state = solve(law, u, loads, previous, rng, guesses=False)
        total, f, state = solve(law, u, loads, previous, rng, guesses=True)
        assert np.array_equal(state, want_state)
        np.testing.assert_allclose(f, want_f, rtol=0, atol=1e-12 * np.abs(want_f).max())
        assert total == pytest.approx(want_total, rel=1e-12, abs=1e-12 * np.abs(want_f).max())
