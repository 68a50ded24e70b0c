"""One sweep cell: simulate, analyse, and keep the figures a store holds (the worker's task).

Per cell (docs/sweeps.md): the regime as an index into analysis.REGIMES, slips and partial slips
per period, frequency [Hz], flattening [cents, positive = flat], transient length [periods;
+inf = over 25 or never, NaN = not a start from rest], the largest contact temperature rise [K;
NaN without a thermal friction law], and the bridge force over the last WAVE_PERIODS nominal
periods, resampled to WAVE_SAMPLES points so that cells at different sample rates line up;
over the same span, for the explorer, the stick/slip state of every contact point (MAPS: int8,
the sample at or before each of MAP_SAMPLES instants) and, for a thermal law, its temperature
rise [K] (float16).

Outside the kernel a cell costs about 2 ms of CPU (benchmarks/analysis_cost.py: 1.5-1.6 ms for
its plan and analysis and 0.4 ms for storing its waveform and maps, plus 1.6-2.1 ms per store of
the figure arrays, which the cells of the last 2 s share; benchmarks/RESULTS.md, "Session 10:
start-up and outside the kernel"): the analysis runs compiled (analysis/compiled.py, without the
GIL), and the plans of cells that differ only in their force share everything but it
(``cell_plan``): the reflection kernels, the contact points and the start are the same, so the
plan is built once per beta (of a Schelleng sweep) and its force replaced.
"""

from __future__ import annotations

import threading
from dataclasses import replace

import numpy as np

from ..motion import Constant
from ..parameters import SIMULATE
from ..run import Run, build_plan
from ..stream import check_fits, run_in_memory

WAVE_PERIODS = 4
WAVE_SAMPLES = 1024

# name -> (dtype, fill value for cells not yet computed, attributes)
RESULTS = {
    "regime": ("int8", -1, {"long_name": "regime of the motion"}),
    "slips_per_period": ("float32", np.nan, {"units": "1", "long_name": "main slips per period"}),
    "partial_slips_per_period": ("float32", np.nan, {"units": "1", "long_name": "partial slips per period"}),
    "frequency_hz": ("float32", np.nan, {"units": "Hz", "long_name": "playing frequency"}),
    "flattening_cents": ("float32", np.nan, {"units": "cent", "long_name": "flattening below f0 (positive = flat)"}),
    "transient_periods": ("float32", np.nan, {"units": "1", "long_name": "periods until Helmholtz motion from rest",
                                              "comment": "inf: over 25 periods or never; NaN: not a start from rest"}),
    "max_temperature_rise_k": ("float32", np.nan, {"units": "K",
                                                   "long_name": "largest contact temperature above ambient"}),
}
WAVE = ("bridge_force_tail", "float32", {"units": "N", "long_name": f"bridge force, last {WAVE_PERIODS} nominal periods"})
MAP_SAMPLES = 512
NO_POINT = -2           # state_tail of a point the cell's bow does not have (a sweep over hairs)
# name -> (dtype, fill value, attributes) of the per-point records over the WAVE span, (MAP_SAMPLES, point)
MAPS = {
    "state_tail": ("int8", NO_POINT, {"long_name": f"stick/slip state, last {WAVE_PERIODS} nominal periods",
                                      "flag_meanings": "0 stick, 1 slip, -1 reverse slip, -2 no such point"}),
    "temperature_tail": ("float16", np.nan, {"units": "K", "long_name": "contact temperature rise, "
                                             f"last {WAVE_PERIODS} nominal periods"}),
}


def _number(x) -> float:
    return np.nan if x is None else float(x)


def tails(plan, outputs: dict) -> dict:
    """The last WAVE_PERIODS nominal periods of a run with ``plan`` and kernel ``outputs``
    (plan.empty_outputs): WAVE and MAPS entries (no temperature_tail without a thermal law), on
    the run's time axes (run.run_dataset: step n at n dt, the per-point rows every plan.every steps)."""
    span = WAVE_PERIODS / plan.string.f0
    end = (plan.n_steps - 1) * plan.dt
    # the steps from the last record row at or before the span's start: the same times and values
    # as over the whole run (np.interp and searchsorted find the same intervals), without the rest
    first = min(max(0, int((end - span) / plan.dt) - 1) // plan.every * plan.every, plan.n_steps - 1)
    time = np.arange(first, plan.n_steps) * plan.dt
    out = {WAVE[0]: np.interp(end - span + span * np.arange(WAVE_SAMPLES) / WAVE_SAMPLES, time,
                              outputs["bridge_force"][first:]).astype(np.float32)}
    ptime = time[:: plan.every]
    at = np.searchsorted(ptime, end - span + span * np.arange(MAP_SAMPLES) / MAP_SAMPLES, side="right") - 1
    at = first // plan.every + np.clip(at, 0, ptime.size - 1)
    for name, (dtype, _, _) in MAPS.items():
        key = name.removesuffix("_tail")
        if key != "temperature" or plan.friction.thermal:
            out[name] = outputs[key][at].astype(dtype)
    return out


def figures(run) -> dict:
    """The figures a store keeps of ``run`` (a simulated Run, record='all'): keys of RESULTS,
    WAVE and MAPS, read from its plan and kernel outputs (no Dataset is built)."""
    from ..analysis import REGIMES, analyze

    plan, outputs = run.kernel_result
    a = analyze(run)
    if plan.start != "rest":
        transient = np.nan
    elif not a.transient_established:
        transient = np.inf
    else:
        transient = float(a.transient_periods)
    thermal = plan.friction.thermal
    return {"regime": REGIMES.index(a.regime), "slips_per_period": _number(a.slips_per_period),
            "partial_slips_per_period": _number(a.partial_slips_per_period),
            "frequency_hz": _number(a.frequency_hz), "flattening_cents": _number(a.flattening_cents),
            "transient_periods": transient,
            "max_temperature_rise_k": float(outputs["temperature"].max()) if thermal else np.nan} | tails(plan, outputs)


TEMPLATE_BYTES = 64e6          # per-step arrays of the plans cell_plan keeps: the 20 betas of a sweep of 1-s cells
_templates: dict = {}           # the simulate arguments less the force -> the plan of the first such cell
_lock = threading.Lock()


def _per_step_bytes(plan) -> int:
    return sum(a.nbytes for a in plan.controls().values())


def cell_plan(arguments: dict):
    """build_plan(**arguments) (the same plan, bit for bit), checked to fit in memory
    (stream.check_fits): for a constant force, the plan of an earlier cell with the same other
    arguments with its force replaced (a force changes the bow's force profile and the per-step
    force, nothing else of a plan); else built."""
    force = arguments.get("force")
    rest = tuple(sorted((k, v) for k, v in arguments.items() if k != "force"))
    try:
        hash(rest)
    except TypeError:                                   # a profile or table among the arguments
        rest = None
    constant = isinstance(force, (int, float)) and not isinstance(force, bool) and arguments.get("gesture") is None
    template = _templates.get(rest) if constant and rest is not None else None
    if template is None:
        plan = build_plan(**arguments)
        check_fits(plan, plan.duration, streamed=False)
        if constant and rest is not None and isinstance(plan.motion.force, Constant):
            with _lock:                                 # the oldest go first
                while _templates and sum(map(_per_step_bytes, _templates.values())) + _per_step_bytes(plan) \
                        > TEMPLATE_BYTES:
                    _templates.pop(next(iter(_templates)))
                _templates[rest] = plan
        return plan
    SIMULATE["force"].check(force)
    value = float(force)
    return replace(template, motion=replace(template.motion, force=Constant(value)),
                   f_bow=np.full(template.n_steps, value))


def run_cell(arguments: dict) -> dict:
    """The store's figures for one simulate call with ``arguments`` (the same figures, bit for
    bit: tests/test_sweep.py)."""
    plan = cell_plan(arguments)
    return figures(Run.from_outputs(plan, run_in_memory(plan)))


def run_batch(cells: list[tuple[tuple, dict]]) -> list[tuple[tuple, dict]]:
    """(index, figures) for each (index, arguments) of a batch: one task for an executor."""
    return [(index, run_cell(arguments)) for index, arguments in cells]
