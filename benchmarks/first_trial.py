"""How close the coupled solve's first trial S comes to the step's solution, for three predictors.

    PYTHONPATH=src python3 benchmarks/first_trial.py [--duration 0.2]

The coupled friction solve (engines/numba/kernel.py, solve_contacts) starts its Newton iteration
on S = sum_i f_i from the last two steps' S extrapolated linearly; where every contact slips it
then needs about two trial S per step (RESULTS.md, "Session 8: slipping contacts"). A trial could
be saved only if the first one were within about 1e-7 of the solution, so that one Newton step
lands below the 1e-14 stop. For cello D, 6 hairs, beta 0.1, the friction curve and a Helmholtz
start, at four bow forces, this runs the numba engine once in double precision and, over the steps
after the first 2000 whose branches (stick, slip either way) are those of the step before, prints
the error |S_pred - S| / (|S| + sum |f_i|) of

* ``linear``: 2 S[n-1] - S[n-2] (the kernel's);
* ``quadratic``: 3 S[n-1] - 3 S[n-2] + S[n-3];
* ``tangent``: each slipping point's force moved along its slope df/du at the last step's
  solution to this step's u_i + y_t S, each sticking point's -(u_i + y_t S) / y exactly, solved
  for S in closed form (u_i this step's arriving velocity less the bow's, known before the solve).

Median, 90th percentile and the share of steps below 1e-7.
"""

from __future__ import annotations

import argparse

import numpy as np
from slip_cost import contact_inputs, recorded_outputs

from bowedstring.run import build_plan

FORCES = (0.002, 0.02, 0.3, 2.0)           # N
SETTING = {"string": "cello-D", "friction": "friction-curve", "beta": 0.1, "hairs": 6}
SKIP = 2000                                 # steps left out at the start


def errors(force: float, duration: float) -> dict:
    """Each predictor's relative errors over the steps that keep their branches."""
    plan = build_plan(**SETTING, force=force, duration=duration)
    c = contact_inputs(*recorded_outputs(plan), coupled_bow=True)
    y, y_t, f, st, total, u, load = c["y"], c["y_t"], c["forces"], c["states"], c["totals"], c["u"], c["loads"]
    slope = plan.friction.slope(c["speeds"])
    dfdu = np.where(st != 0, -load * slope / (1.0 + y * load * slope), -1.0 / y)
    at = u + y_t * total[:, None]
    size = np.abs(f).sum(axis=1) + np.abs(total)
    found = {"linear": [], "quadratic": [], "tangent": []}
    for n in range(SKIP, total.size):
        p = n - 1
        if not np.array_equal(st[n], st[p]):
            continue
        slip = st[p] != 0
        rhs = np.sum(f[p, slip] + dfdu[p, slip] * (u[n, slip] - at[p, slip])) - np.sum(u[n, ~slip]) / y
        tangent = rhs / (1.0 - y_t * np.sum(dfdu[p, slip]) + np.count_nonzero(~slip) * y_t / y)
        guesses = {"linear": 2.0 * total[p] - total[p - 1],
                   "quadratic": 3.0 * total[p] - 3.0 * total[p - 1] + total[p - 2], "tangent": tangent}
        for name, guess in guesses.items():
            found[name].append(abs(guess - total[n]) / size[n])
    return {name: np.array(e) for name, e in found.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=0.2, help="simulated s per force")
    args = parser.parse_args()
    print("| force [N] | steps kept | predictor | median | 90th percentile | share below 1e-7 |\n|---|---|---|---|---|---|")
    for force in FORCES:
        for name, e in errors(force, args.duration).items():
            print(f"| {force} | {e.size} | {name} | {np.median(e):.1e} | {np.quantile(e, 0.9):.1e} | "
                  f"{np.mean(e < 1e-7):.2f} |")


if __name__ == "__main__":
    main()
