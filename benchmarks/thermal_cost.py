"""Where a thermal law's kernel step goes: the whole step, the coupled friction solve, the heat steps.

    PYTHONPATH=src python3 benchmarks/thermal_cost.py [--repeats 5] [--duration 0.5] [--friction enhanced-thermal]
    PYTHONPATH=src python3 benchmarks/thermal_cost.py --kernel-only       # the first column alone, quicker

For each cell (CELLS: cello D, beta 0.1, 6 hairs at 2 mN (every contact slips), 0.3 N
(Helmholtz motion) and 2 N (raucous); Helmholtz start) it runs the numba engine once with every
output recorded in double precision and prints, in CPU ns of this thread per step (best of
``repeats``):

* ``kernel``: the whole compiled loop;
* ``solve``: the coupled friction solve alone (the tree's own ``solve_contacts``), replayed on
  every step's contact inputs rebuilt from the recorded outputs (slip_cost.contact_inputs: the
  loads at the recorded temperatures, kappa F m(T), m the law's table); slip_cost.py
  ``--friction enhanced-thermal`` splits it into sticking and slipping steps;
* ``heat``: the law's heat steps alone (its ``settle`` for each point with the step's recorded
  force, state and sliding speed, then its ``end_step``), replayed over every step from a cold
  start; ``heat, no source``: the same with every force zero (no heat source, so no implicit
  temperature solve: heat - this is that solve's cost); ``heat, sticking``: every point sticking
  (the diffusion modes' update without the wash-out, the implicit solve or the conveyor loss);
* ``rest``: kernel - solve - heat (the reflection kernels' dot products, the gap taps, the ring
  buffers, the loads and the records; negative where the parts overlap in the kernel more than
  in the replays, as where every contact slips);
* ``replay error``: the largest |T| difference [K] between the heat replay and the recorded
  temperatures (shows that the replay follows the kernel's own heat balance).

The replays call the tree's own compiled functions, so the script measures whichever tree
PYTHONPATH points at. Results: RESULTS.md, "Session 10: the enhanced-thermal kernel".
"""

from __future__ import annotations

import argparse
from functools import partial

import numpy as np
from numba import njit
from slip_cost import contact_inputs, cpu_best, kernel_module, make_replays, print_table, recorded_run

from bowedstring.run import build_plan

CELLS = (("6 hairs, 2 mN", 0.002), ("6 hairs, 0.3 N", 0.3), ("6 hairs, 2 N", 2.0))
SETTING = {"string": "cello-D", "beta": 0.1, "hairs": 6}


def make_heat_replay(module):
    """A compiled replay of the law's heat steps on recorded results (module docstring)."""
    settle, end_step, probe = module.settle, module.end_step, module.probe

    @njit(cache=False, error_model='numpy')
    def replay(params, forces, states, speeds, normals, loads, fstate, temps):
        for n in range(forces.shape[0]):
            for i in range(forces.shape[1]):
                temps[n, i] = probe(params, fstate, i)
                settle(params, fstate, i, forces[n, i], states[n, i], speeds[n, i], normals[n, i], loads[n, i])
            end_step(params, fstate)

    return replay


def measure(label, force, friction, duration, repeats, kernel_only=False):
    """One cell's figures (module docstring); ``kernel_only``: the whole kernel's alone."""
    plan = build_plan(**SETTING, friction=friction, force=force, duration=duration)
    state, outputs, kernel_s = recorded_run(plan, repeats)
    if kernel_only:
        return {"cell": label, "kernel": 1e9 * kernel_s / plan.n_steps}

    params = state.params
    c = contact_inputs(state, outputs, True)
    f, st, normals, loads, speeds = c["forces"], c["states"], c["normals"], c["loads"], c["speeds"]
    temp = outputs["temperature"]
    module = kernel_module(state.law)
    coupled, _ = make_replays(module)
    steps = np.arange(2, st.shape[0])
    solve = partial(coupled, params, c["y"], c["y_t"], steps, c["u"], loads, c["caps"], st, speeds, c["totals"],
                    st[0].copy(), np.zeros_like(state.waves.contacts))
    solve()
    replay = make_heat_replay(module)
    temps = np.zeros_like(temp)

    def heat(forces, states, chosen_speeds):
        replay(params, forces, states, chosen_speeds, normals, loads, np.zeros_like(state.fstate), temps)

    heat(f, st, speeds)
    error = float(np.abs(temps - temp).max())
    still = np.zeros_like(st)
    n = plan.n_steps
    row = {"cell": label, "kernel": 1e9 * kernel_s / n,
           "solve": 1e9 * cpu_best(solve, repeats) / steps.size,
           "heat": 1e9 * cpu_best(partial(heat, f, st, speeds), repeats) / n,
           "heat, no source": 1e9 * cpu_best(partial(heat, np.zeros_like(f), st, speeds), repeats) / n,
           "heat, sticking": 1e9 * cpu_best(partial(heat, f, still, np.zeros_like(speeds)), repeats) / n}
    row["rest"] = row["kernel"] - row["solve"] - row["heat"]
    row["slipping share"] = float((st != 0).mean())
    row["replay error [K]"] = error
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--duration", type=float, default=0.5, help="simulated s per cell")
    parser.add_argument("--friction", default="enhanced-thermal", help="a thermal law")
    parser.add_argument("--kernel-only", action="store_true", help="the whole kernel's time alone")
    args = parser.parse_args()
    print_table([measure(*cell, args.friction, args.duration, args.repeats, args.kernel_only) for cell in CELLS],
                "{:.3g}")


if __name__ == "__main__":
    main()
