"""The numba engine's records: a plan's numbers and arrays in the kernel's layout (KernelInputs),
and the output arrays (KernelOutputs). NamedTuples, so that the kernel reads them by name
(numba types each field) and no caller lists the kernel's arguments in order."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ...plan import READ_STEP, Plan


class KernelInputs(NamedTuple):
    """A plan for kernel.simulate. Shapes: N points, F wave families, K taps."""

    v_bow: np.ndarray              # (n_steps,) bow speed [m/s] of the block
    f_bow: np.ndarray              # (n_steps,) bow force [N] of the block
    share: np.ndarray              # (N,) fraction of the bow force on each point
    adm: np.ndarray                # (F,) admittance 1 / (2 Z) per wave family [s/kg]
    z0: float                      # transverse impedance [kg/s] (the bridge force 2 z0 x)
    bridge_lag: np.ndarray         # (F,) int64: lag of the bridge side's taps [steps]
    bridge_taps: np.ndarray        # (F, K) reversed taps, zero-padded at the front ...
    bridge_pad: np.ndarray         # (F,) int64: ... by this many zeros (skipped)
    finger_lag: np.ndarray         # the same for the finger side
    finger_taps: np.ndarray
    finger_pad: np.ndarray
    force_lag: int                 # bow -> bridge delay of the bridge force [steps]
    force_taps: np.ndarray         # (K,) its reversed taps
    gap_lag: np.ndarray            # (G,) int64: a wave crossing a gap arrives as
    gap_taps: np.ndarray           # (G, 2): a x[n - lag] + b x[n - lag - 1], for the first G families
                                   # (G < F: torsion on a bow of several points, solved within the step)
    every: int                     # per-point outputs every this many steps (0: none)
    travel_extras: np.ndarray      # (3, n_steps) a moving bow's extra delays of the block (plan.Travel.extras),
                                   # or (3, 0): a still bow
    travel: np.ndarray             # (2,) READ_STEP, bridge-force delay at beta_lo [samples] (plan.Travel)
    inv_ratio: np.ndarray          # (F,) c / c_family (plan.Travel)
    span: np.ndarray               # (F,) the extra bridge-side round trip at the largest beta [samples] (plan.Travel)
    tilt_bow: np.ndarray           # (n_steps,) tilt weight slope of the block, or empty: fixed weights
    tilt_share: np.ndarray         # (N,) lin_i / N, lin_i = 2 i / (N - 1) - 1 (0 for a point bow)


class KernelOutputs(NamedTuple):
    """The arrays of plan.empty_outputs, by the same names."""

    bridge_force: np.ndarray
    velocity: np.ndarray
    friction_force: np.ndarray
    state: np.ndarray
    temperature: np.ndarray


def reversed_stack(kernels) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lags, taps, pads): each family's taps reversed and zero-padded at the front to one width,
    and the number of padding zeros (the kernel skips them)."""
    width = max(k.taps.size for k in kernels)
    taps = np.zeros((len(kernels), width))
    for row, k in zip(taps, kernels):
        row[width - k.taps.size:] = k.taps[::-1]
    pads = np.array([width - k.taps.size for k in kernels], dtype=np.int64)
    return np.array([k.lag for k in kernels], dtype=np.int64), taps, pads


def kernel_inputs(plan: Plan) -> KernelInputs:
    """``plan`` in the kernel's layout (a block replaces the controls: block_controls)."""
    b_lag, b_taps, b_pad = reversed_stack(plan.bridge)
    f_lag, f_taps, f_pad = reversed_stack(plan.finger)
    travel, n_fam = plan.travel, len(plan.impedances)
    lin = np.linspace(-1.0, 1.0, plan.bow.hairs) if plan.bow.hairs > 1 else np.zeros(1)
    return KernelInputs(v_bow=plan.v_bow, f_bow=plan.f_bow, share=plan.bow.weights / plan.bow.hairs,
                        adm=0.5 / np.asarray(plan.impedances), z0=float(plan.string.impedance),
                        bridge_lag=b_lag, bridge_taps=b_taps, bridge_pad=b_pad,
                        finger_lag=f_lag, finger_taps=f_taps, finger_pad=f_pad,
                        force_lag=int(plan.force.lag), force_taps=plan.force.taps[::-1].copy(),
                        gap_lag=np.array([k.lag for k in plan.gaps], dtype=np.int64),
                        gap_taps=np.array([k.taps for k in plan.gaps]), every=int(plan.every),
                        travel_extras=plan.travel_extras,
                        travel=np.array([READ_STEP, travel.force_delay if travel else 0.0]),
                        inv_ratio=travel.inv_ratio if travel else np.zeros(n_fam),
                        span=travel.span if travel else np.zeros(n_fam),
                        tilt_bow=plan.tilt_bow, tilt_share=lin / plan.bow.hairs)


def block_controls(inputs: KernelInputs, block: Plan) -> KernelInputs:
    """``inputs`` with the per-step controls of ``block`` (stream.run_blocks)."""
    return inputs._replace(v_bow=block.v_bow, f_bow=block.f_bow, travel_extras=block.travel_extras,
                           tilt_bow=block.tilt_bow)
