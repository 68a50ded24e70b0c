"""Cost of the kernel's friction solve on sticking and on slipping steps, per contact point.

    PYTHONPATH=src python3 benchmarks/slip_cost.py [--repeats 5] [--duration 0.5] [--friction friction-curve]

For each cell (CELLS: cello D at beta 0.1, 6 hairs at 2 mN, 0.3 N and 2 N, and the point bow at
0.3 N; Helmholtz start; the friction curve unless ``--friction`` names another law) it runs the
numba engine once with every output recorded and prints:

* the whole kernel's CPU time per step [ns] (thread time, best of ``repeats``);
* the friction solve alone, replayed on the contact inputs of every step rebuilt from the
  outputs of a run recorded in double precision (u_i = v_i - v_bow - y f_i - y_t S, the loads
  (for a thermal law kappa F m(T) at the recorded temperatures), the states and the sliding speeds of the step before, the last two steps' S), split into
  the steps where every point sticks before and after ("sticking") and the others
  ("slipping"): CPU ns per step and per contact point, best of ``repeats``, and how many steps
  of each kind.

The replay calls the tree's own compiled solve (the specialised kernel module's
``solve_contacts`` for a bow of several points with torsion, the law's ``contact`` per point
for the point bow), so it measures whichever tree PYTHONPATH points at. CPU time of this thread:
read ratios from one session on a shared machine. Results: RESULTS.md, "the coupled solve on
slipping contacts".
"""

from __future__ import annotations

import argparse
import sys
import time
from functools import partial

import numpy as np
from numba import njit

from bowedstring.engines import get_engine
from bowedstring.engines.numba.friction_thermal import INV_T_STEP, KAPPA, TEMPERATURE
from bowedstring.engines.numba.specialise import kernel_for
from bowedstring.plan import empty_outputs
from bowedstring.run import build_plan

CELLS = (("6 hairs, 2 mN", 6, 0.002), ("6 hairs, 0.3 N", 6, 0.3), ("6 hairs, 2 N", 6, 2.0),
         ("point bow, 0.3 N", 1, 0.3))
SETTING = {"string": "cello-D", "beta": 0.1}


def kernel_module(law):
    """The module of the loop specialised on ``law`` (its solve_contacts, contact, C_* rows)."""
    return sys.modules[kernel_for(law).py_func.__module__]


def make_replays(module):
    """Compiled replay loops over chosen steps, on ``module``'s own solve functions."""
    solve_contacts, contact = module.solve_contacts, module.contact
    C_U, C_LOAD, C_CAP, C_SPEED, C_TOTAL = module.C_U, module.C_LOAD, module.C_CAP, module.C_SPEED, module.C_TOTAL

    @njit(cache=False, error_model='numpy')
    def coupled(params, y, y_t, steps, u, loads, caps, before, speeds, totals, state, contacts):
        acc = 0.0
        for n in steps:
            for i in range(state.size):
                contacts[C_U, i], contacts[C_LOAD, i], contacts[C_CAP, i] = u[n, i], loads[n, i], caps[n, i]
                contacts[C_SPEED, i] = speeds[n - 1, i]
                state[i] = before[n - 1, i]
            contacts[C_TOTAL, 0], contacts[C_TOTAL, 1] = totals[n - 1], totals[n - 2]
            acc += solve_contacts(params, y, y_t, state, contacts)
        return acc

    @njit(cache=False, error_model='numpy')
    def single(params, y, steps, u, normals, before, fstate, temperature):
        acc = 0.0
        for n in steps:
            for i in range(u.shape[1]):
                if temperature.shape[0] > 0:                # a thermal law: the step's own temperature
                    fstate[i, TEMPERATURE] = temperature[n, i]
                acc += contact(params, u[n, i], y, normals[n, i], before[n - 1, i], fstate, i)[0]
        return acc

    return coupled, single


def cpu_best(fn, repeats):
    """Best CPU time [s] of this thread over ``repeats`` calls of ``fn``."""
    best = np.inf
    for _ in range(repeats):
        t0 = time.thread_time()
        fn()
        best = min(best, time.thread_time() - t0)
    return best


def recorded_outputs(plan):
    """(state, outputs) of the numba engine on ``plan``: the state after one run with every output
    recorded in double precision (the replays' inputs)."""
    engine = get_engine("numba")
    outputs = {k: v.astype(np.float64) if v.dtype == np.float32 else v for k, v in empty_outputs(plan).items()}
    state = engine.start(plan)
    engine.advance(state, plan, outputs)
    return state, outputs


def recorded_run(plan, repeats):
    """(state, outputs, kernel CPU s) of the numba engine on ``plan``: ``recorded_outputs``, and
    the whole kernel's CPU time, best of ``repeats`` runs with the plan's own outputs."""
    engine = get_engine("numba")
    engine.advance(engine.start(plan), plan, empty_outputs(plan))      # compiles or loads

    def whole():
        engine.advance(engine.start(plan), plan, empty_outputs(plan))

    return (*recorded_outputs(plan), cpu_best(whole, repeats))


def contact_inputs(state, outputs, coupled_bow):
    """Every step's contact inputs rebuilt from a recorded run (module docstring): a dict of the
    admittances y, y_t, and per step (and point) u, the normal forces, the loads and sticking
    limits, the friction forces, the states, the sliding speeds and the sums S of the forces."""
    ki, params = state.inputs, state.params
    # the coupled solve's point admittance is the transverse family's (kernel._coupled_step), the
    # single point's the sum over the families (kernel._loop)
    y = float(ki.adm[0]) if coupled_bow else float(ki.adm.sum())
    y_t = float(ki.adm[1]) if ki.adm.size > 1 else 0.0
    v_bow = ki.v_bow[:, None]
    f, st = outputs["friction_force"], outputs["state"].astype(np.int8)
    totals = f.sum(axis=1)
    normals = np.ascontiguousarray(ki.f_bow[:, None] * ki.share[None, :])
    loads, at_rest = normals, params.mu_s
    if outputs["temperature"].size:                 # a thermal law: kappa F m(T), sticking to h(0) or 1 times that
        grid = np.arange(params.table.size) / params.thermal[INV_T_STEP]
        loads = normals * params.thermal[KAPPA] * np.interp(outputs["temperature"], grid, params.table)
        at_rest = 1.0 if params.plastic else params.mu_s
    return {"y": y, "y_t": y_t, "u": outputs["velocity"] - v_bow - y * f - (y_t * totals[:, None] if coupled_bow else 0.0),
            "normals": normals, "loads": loads, "caps": loads * at_rest, "forces": f, "states": st,
            "speeds": np.where(st != 0, np.abs(outputs["velocity"] - v_bow), 0.0), "totals": totals}


def measure(label, hairs, force, friction, duration, repeats):
    """One cell's figures (module docstring)."""
    plan = build_plan(**SETTING, friction=friction, hairs=hairs, force=force, duration=duration)
    state, outputs, kernel_s = recorded_run(plan, repeats)
    ki = state.inputs
    coupled_bow = hairs > 1 and ki.adm.size > len(ki.gap_lag)
    c = contact_inputs(state, outputs, coupled_bow)
    y, y_t, st = c["y"], c["y_t"], c["states"]
    sticking = (st[2:] == 0).all(axis=1) & (st[1:-1] == 0).all(axis=1)
    steps = np.arange(2, st.shape[0])
    groups = {"sticking": steps[sticking], "slipping": steps[~sticking]}
    coupled, single = make_replays(kernel_module(state.law))
    row = {"cell": label, "kernel ns/step": 1e9 * kernel_s / plan.n_steps}
    for name, chosen in groups.items():
        if chosen.size == 0:
            row[f"{name} steps"], row[f"{name} ns/contact"] = 0, float("nan")
            continue
        if coupled_bow:
            call = partial(coupled, state.params, y, y_t, chosen, c["u"], c["loads"], c["caps"], st, c["speeds"],
                           c["totals"], st[0].copy(), np.zeros_like(state.waves.contacts))
        else:
            call = partial(single, state.params, y, chosen, c["u"], c["normals"], st, state.fstate,
                           outputs["temperature"])
        call()
        row[f"{name} steps"] = int(chosen.size)
        row[f"{name} ns/contact"] = 1e9 * cpu_best(call, repeats) / chosen.size / hairs
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--duration", type=float, default=0.5, help="simulated s per cell")
    parser.add_argument("--friction", default="friction-curve", help="the friction law")
    args = parser.parse_args()
    print_table([measure(*cell, args.friction, args.duration, args.repeats) for cell in CELLS])


def print_table(rows, number="{:.1f}"):
    """``rows`` (dicts with the same keys) as a Markdown table, floats formatted by ``number``."""
    keys = list(rows[0])
    print("| " + " | ".join(keys) + " |\n|" + "---|" * len(keys))
    for row in rows:
        print("| " + " | ".join(number.format(v) if isinstance(v, float) else str(v) for v in row.values()) + " |")


if __name__ == "__main__":
    main()
