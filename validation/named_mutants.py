"""The eight bugs that issue 11 (item 7) found surviving the suite, applied one at a time to a
scratch copy of src/ (a text patch each), with the tests that must catch them: each must fail
(docs/testing.md, "The named survivors").

Usage (from the project root)::

    python3 validation/named_mutants.py            # all eight
    python3 validation/named_mutants.py damping-denominator group-velocity

Prints one line per mutant: killed (the tests failed) or SURVIVED, with the failing tests.
Exit code 1 if any survives, or if a patch no longer applies (the code it targets moved: update
the patch).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
REF = "tests/test_reference_values.py"

# name: (file under src/bowedstring, text as it is, text of the bug, tests that must fail, what it is)
MUTANTS = {
    "damping-denominator": (
        "strings.py", "self.eta_B * stiffness_ratio * omega) / (1.0 + stiffness_ratio)",
        "self.eta_B * stiffness_ratio * omega)",
        ["tests/test_strings.py::test_partials_and_q_by_hand"],
        "Woodhouse's damping law without its 1/(1 + B' n^2)"),
    "hyperbolic-amplitude": (
        "friction/curve.py", '(("hyperbolic", mu_s - mu_d, v0, 0.0),)', '(("hyperbolic", mu_s, v0, 0.0),)',
        [f"{REF}::test_hyperbolic_values"],
        "the hyperbolic law's amplitude mu_s instead of mu_s - mu_d"),
    "bridge-tap-delay": (
        "plan.py", "force=reflection.delay_kernel(tau_lo / 2, min_lag=0)", "force=reflection.delay_kernel(tau_lo, min_lag=0)",
        ["tests/test_numerics.py::test_flyback_reaches_the_bridge_x_over_c_after_the_slip"],
        "the bridge-force tap delayed by the whole bow-bridge-bow time instead of half"),
    "resume-ignores-friction-options": (
        "sweep/spec.py", '"friction_options": self.friction_options}', '"friction_options": {}}',
        [f"{REF}::test_resume_refused_for_any_changed_option"],
        "a sweep resume that ignores --kappa/--rosin/--ambient"),
    "group-velocity": (
        "strings.py", "c_group = self.wave_speed * (1.0 + 2.0 * s) / np.sqrt(1.0 + s)",
        "c_group = self.wave_speed * np.sqrt(1.0 + s)",
        ["tests/test_strings.py::test_attenuation_uses_the_group_velocity"],
        "the attenuation with the phase velocity instead of the group velocity"),
    "min-periodicity": (
        "analysis/regimes.py", "min_periodicity: float = 0.9 ", "min_periodicity: float = 0.5 ",
        [f"{REF}::test_periodicity_threshold_on_a_built_signal"],
        "min_periodicity 0.9 -> 0.5"),
    "down-bow-only": (
        "analysis/result.py", "polarity = 1.0 if rec.bow_velocity[-1] >= 0 else -1.0", "polarity = 1.0",
        ["tests/test_analysis.py::test_up_bow_reads_as_down_bow"],
        "the analysis' bowing direction fixed at down-bow"),
    "eta-a-in-hz": (
        "strings.py", "self.eta_F * omega + self.eta_A + self.eta_B", "self.eta_F * omega + 2 * np.pi * self.eta_A + self.eta_B",
        ["tests/test_strings.py::test_partials_and_q_by_hand"],
        "eta_A taken in Hz (times 2 pi) instead of rad/s"),
}


def run_one(name: str) -> tuple[str, str]:
    """(verdict, detail) of one mutant: 'killed', 'SURVIVED' or 'STALE' (the patch did not apply)."""
    path, old, new, tests, _ = MUTANTS[name]
    with tempfile.TemporaryDirectory(prefix="bs-mutant-") as tmp:
        src = Path(tmp) / "src"
        shutil.copytree(ROOT / "src", src, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
        target = src / "bowedstring" / path
        text = target.read_text()
        if text.count(old) != 1:
            return "STALE", f"{path}: the text to patch is found {text.count(old)} times"
        target.write_text(text.replace(old, new))
        env = os.environ | {"PYTHONPATH": str(src)}
        done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *tests], cwd=ROOT,
                              env=env, capture_output=True, text=True)
        failed = sorted(set(re.findall(r"^FAILED (\S+)", done.stdout, flags=re.M)))
        summary = done.stdout.strip().splitlines()[-1] if done.stdout.strip() else done.stderr[-200:]
        return ("killed" if done.returncode == 1 and failed else "SURVIVED"), f"{summary}; failed: {', '.join(failed)}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help="default: all of " + ", ".join(MUTANTS))
    args = parser.parse_args()
    unknown = sorted(set(args.names) - set(MUTANTS))
    if unknown:
        parser.error(f"unknown mutant(s) {', '.join(unknown)}; known: {', '.join(MUTANTS)}")
    bad = 0
    for name in args.names or MUTANTS:
        verdict, detail = run_one(name)
        bad += verdict != "killed"
        print(f"{name:34s} {verdict:9s} {MUTANTS[name][4]}\n{'':34s} {detail}", flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
