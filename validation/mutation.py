"""Mutation run of the shared model code with mutmut 3, one group of modules at a time, each
against its own narrow tests (docs/testing.md, "Mutation testing").

mutmut reads a single ``[tool.mutmut]`` table and, for each mutant, runs the tests that reached
the mutated function. Run over every module at once, a mutant of a function every test calls
(``String.wave_speed``) would run every test file; so each group gets a scratch copy of the
project, ``.mutation/GROUP/`` (git-ignored), whose pyproject.toml names that group's modules and
test files, and mutmut runs there. The counts of every group are written to
``.mutation/GROUP/summary.json`` and printed as one table; ``mutmut show NAME`` in the group's
folder shows a mutant's diff.

Usage (from the project root)::

    python3 validation/mutation.py                      # every group, 2 mutants at a time
    python3 validation/mutation.py bow friction --max-children 1
    python3 validation/mutation.py strings --rerun      # the same mutants against today's tests
    python3 validation/mutation.py store --confirm      # timed-out mutants' tests again, each on its own
    python3 validation/mutation.py plan --rerun --only NAME ...     # only these; the rest count as survivors
    python3 validation/mutation.py --report             # the table of the runs done so far
    python3 validation/mutation.py plan --carry .mutation/plan-session8   # an earlier run's mutants in today's code

String mutants (a literal's case changed or wrapped in "XX") are left out by default: in these
modules the literals are error messages, ``describe()`` keys and registry names (see
docs/testing.md for the count of a run with them, ``--strings``).
"""

from __future__ import annotations

import argparse
import ast
import difflib
import json
import os
import random
import re
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SCRATCH = ROOT / ".mutation"
PKG = "src/bowedstring/"

# Tests that fail on the branch point of this session for reasons outside the mutated code (the
# reflection underflow and the seed-case pitch, owned by other helpers): mutmut needs a green run.
DESELECT = (
    "tests/test_strings.py::test_table_string_realises_its_q",
    "tests/test_strings.py::test_table_source_is_kept_in_the_run",
    "tests/test_strings.py::test_cli_string_file",
    "tests/test_thermal.py::test_seed_case_stays_in_helmholtz_motion",
    "tests/test_analysis.py::test_raucous_between_the_periodicity_thresholds",   # its case's periodicity is 0.14 now
)

REF = "tests/test_reference_values.py"
SLOW_RESUME = ("--deselect", f"{REF}::test_resume_refused_for_any_changed_option",
               "--deselect", f"{REF}::test_resume_accepted_with_the_same_options")
# the thermal tests on two 1-s six-hair runs of the seed's case (a module fixture, rebuilt for
# every mutant): the kernel's side of the thermal laws, which the steady-sliding tests also reach
SEED_RUNS = tuple(a for t in ("test_temperatures_finite_and_non_negative", "test_enhanced_peak_against_the_seed",
                              "test_original_law_mean_and_swing_are_published", "test_friction_loop_is_hysteretic")
                  for a in ("--deselect", f"tests/test_thermal.py::{t}"))
# the bad-input tests: they protect each module's checks (parameter named, value and range given)
BAD_INPUT = ["tests/test_cli.py::test_bad_input_names_the_parameter",
             "tests/test_reliability.py::test_inputs_outside_their_range_are_refused_by_name",
             "tests/test_reliability.py::test_bow_weights_that_are_not_numbers_are_refused",
             "tests/test_reliability.py::test_dynamic_friction_above_static_is_refused"]

# the hand-worked start tests: a point bow's and six hairs' Helmholtz start, a moving bow's, the impulse
START_TESTS = ("test_helmholtz_start_is_ideal_helmholtz_motion", "test_six_hair_helmholtz_start_moves_every_point_at_its_own_speed",
               "test_moving_bow_starts_in_the_same_helmholtz_motion", "test_impulse_start_gives_the_bridge_the_impulse",
               "test_six_hair_impulse_is_given_at_the_middle_point")

# the damaged-store tests: lost and corrupt chunks and maps found, repaired and recomputed
STORE_DAMAGE = ("test_deleted_chunks_mean_cells_not_done", "test_corrupt_chunks_are_repaired", "test_lost_maps_mean_cells_not_done",
                "test_an_arrays_damaged_metadata_is_found", "test_a_repaired_store_reads_as_not_finished",
                "test_corrupt_metadata_is_a_clear_error", "test_finishing_steps_run_on_a_rerun_that_computes_nothing")

# group: (modules to mutate, pytest arguments choosing its tests)
GROUPS = {
    "bow": (["bow.py"], [REF, "tests/test_physics.py::test_tilt_weights", *BAD_INPUT, *SLOW_RESUME]),
    "friction": (["friction/*"], [REF, "tests/test_thermal.py", *BAD_INPUT, *SLOW_RESUME, *SEED_RUNS]),
    "strings": (["strings.py"], [REF, "tests/test_strings.py", *BAD_INPUT, *SLOW_RESUME]),
    "starts": (["starts.py"], [*(f"{REF}::{t}" for t in START_TESTS), "tests/test_physics.py",
                               "tests/test_moving_bow.py::test_an_unloaded_moving_bow_leaves_the_string_alone",
                               "-k", "not violin"]),
    "analysis": (["analysis/*"], ["tests/test_analysis.py", "tests/test_api.py::test_recording_analysis_matches_the_run",
                                  "tests/test_api.py::test_recording_regimes_follow_the_motion",
                                  f"{REF}::test_periodicity_threshold_on_a_built_signal", f"{REF}::test_resolved_duration_by_hand",
                                  "tests/test_strokes.py::test_slips_in_windows_count_one_main_slip_per_period_of_helmholtz_motion",
                                  "tests/test_analysis_compiled.py", "tests/test_stream.py::test_long_run_file_analysed_from_its_end"]),
    # (not the killed-sweep test: its sweep runs in a process of its own, outside mutmut's reach)
    "store": (["sweep/store.py"], ["tests/test_sweep.py", REF, *(f"tests/test_reliability.py::{t}" for t in STORE_DAMAGE),
                                   "tests/test_api.py::test_sweep_export_csv", "tests/test_api.py::test_store_opens_in_xarray_without_warning",
                                   "-k", "(resume or store or refused or interrupted or rerun or chunks or maps or corrupt "
                                   "or finishing or export or damaged) and not killed_sweep"]),
    # the chunk files the store's writer writes: byte for byte against Zarr's own, and read back by the store
    "chunks": (["sweep/chunks.py"], ["tests/test_sweep.py", *(f"tests/test_reliability.py::{t}" for t in STORE_DAMAGE),
                                     "-k", "chunk or resume or damaged or corrupt or maps"]),
    # (with the moving bow's tests: the Helmholtz step of a slow beta sweep pins Travel's delays)
    "plan": (["plan.py"], [REF, "tests/test_physics.py", "tests/test_numerics.py", *BAD_INPUT, *SLOW_RESUME,
                           "tests/test_moving_bow.py::test_a_slow_sweep_keeps_the_helmholtz_step_of_beta",
                           "tests/test_moving_bow.py::test_an_unloaded_moving_bow_leaves_the_string_alone",
                           "tests/test_moving_bow.py::test_engines_agree_on_a_moving_bow_with_a_bow_change"]),
}

COPIED = ("src", "tests", "examples", "benchmarks")    # examples/: string files some tests read; benchmarks/: convergence.py
DETECTED = ("killed", "timeout")        # a mutant whose tests fail or never end is caught
CAUGHT_BEFORE = "caught_before_rerun.json"
OWN = "verdicts_on_their_own.json"     # mutant -> its verdict with its tests in a process of its own
CARRIED = "carried.json"               # an earlier run's mutants, found in today's code (_carry)
NOTHING = "no.such.mutant"     # a name that matches no mutant: mutmut generates them and the stats, then stops
STRING_TYPES = ["string.lower", "string.upper", "string.wrap", "string.method.swap"]
# A mutant's tests are stopped, and the mutant counted caught ("timeout"), after
# (TIMEOUT_CONSTANT + their time in the stats run) * TIMEOUT_MULTIPLIER seconds of wall clock.
# mutmut's default, 15 x (1 s + their time), let a mutant whose tests wait forever hold the only
# worker for a quarter of an hour (load 0: a hang). The constant is large because a mutant's
# tests run alone in a fresh child: a module fixture another test paid for in the stats run (a
# small sweep store) is paid again, 60 s at a load of 10 for a test the stats run timed at 1 s.
TIMEOUT_MULTIPLIER = 2.0
TIMEOUT_CONSTANT = 120.0


def _toml_list(items) -> str:
    return "[" + ", ".join(json.dumps(str(i)) for i in items) + "]"


def _pyproject(modules, tests, strings: bool) -> str:
    """The project's pyproject.toml with its [tool.mutmut] table replaced by the group's."""
    text = (ROOT / "pyproject.toml").read_text()
    text = re.sub(r"\n\[tool\.mutmut\]\n.*?(?=\n\[|\Z)", "\n", text, flags=re.S)
    selection = [*tests] + [a for t in DESELECT for a in ("--deselect", t)]
    table = {
        "source_paths": [PKG],
        "only_mutate": [PKG + m for m in modules],
        "pytest_add_cli_args_test_selection": selection,
        "pytest_add_cli_args": ["-p", "no:cacheprovider"],
        "disable_mutation_types": [] if strings else STRING_TYPES,
        "also_copy": [f"{name}/" for name in COPIED[2:]],
    }
    lines = [f"{k} = {_toml_list(v)}" for k, v in table.items()] + [
        "use_git_change_detection = false", f"timeout_multiplier = {TIMEOUT_MULTIPLIER}",
        f"timeout_constant = {TIMEOUT_CONSTANT}"]
    return text.rstrip() + "\n\n[tool.mutmut]\n" + "\n".join(lines) + "\n"


def _prepare(group: str, strings: bool) -> Path:
    modules, tests = GROUPS[group]
    where = SCRATCH / (group + ("-strings" if strings else ""))
    where.mkdir(parents=True, exist_ok=True)
    for name in COPIED:
        shutil.rmtree(where / name, ignore_errors=True)
        shutil.copytree(ROOT / name, where / name, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    (where / "pyproject.toml").write_text(_pyproject(modules, tests, strings))
    return where


def _statuses(where: Path) -> dict[str, str]:
    """mutant name -> status, from ``mutmut results --all true``; a mutant caught before a
    ``--rerun`` (listed in CAUGHT_BEFORE) counts as caught: the tests only grew since; a
    mutant run on its own (OWN) has that verdict."""
    out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=where,
                         capture_output=True, text=True, check=True).stdout
    found = {m.group(1): m.group(2).strip() for m in re.finditer(r"^\s*(\S+__mutmut_\d+): (.+)$", out, flags=re.M)}
    before = json.loads((where / CAUGHT_BEFORE).read_text()) if (where / CAUGHT_BEFORE).exists() else {}
    for name in before.get("caught", ()):
        if found.get(name) == "not checked":
            found[name] = "killed"
    own = where / OWN
    for name, verdict in json.loads(own.read_text()).items() if own.exists() else ():
        if found.get(name) in ("timeout", "not checked"):
            found[name] = verdict
    for name in before.get("rerun", ()):        # a rerun stopped before it reached them: still survivors
        if found.get(name) == "not checked":
            found[name] = "not rerun"
    return found


def _on_their_own(where: Path, names) -> None:
    """Run the tests of each of ``names`` in a fresh process of its own (mutmut's trampoline reads
    the mutant's name from MUTANT_UNDER_TEST), under the wall-clock limit of a mutmut run: a
    failure is a kill, a pass a survivor, a timeout a hang. Verdicts go to OWN.

    mutmut runs each mutant in a child forked from a process with threads; a test that starts a
    sweep there can deadlock on a lock the fork copied held (a store mutant's child was found
    asleep on a futex at 0 % CPU, and the same test run on its own failed in 33 s), which mutmut
    reports as a timeout whatever the mutant does."""
    stats = json.loads((where / "mutants" / "mutmut-stats.json").read_text())
    own = json.loads((where / OWN).read_text()) if (where / OWN).exists() else {}
    for name in names:
        durations = stats["duration_by_test"]          # the quickest first: with -x a kill is found soonest
        tests = sorted(stats["tests_by_mangled_function_name"].get(name.partition("__mutmut_")[0], ()),
                       key=lambda test: (durations.get(test, 0.0), test))
        limit = (TIMEOUT_CONSTANT + sum(durations.get(test, 0.0) for test in tests)) * TIMEOUT_MULTIPLIER
        env = {**os.environ, "MUTANT_UNDER_TEST": name, "PYTHONPATH": str(where / "mutants" / "src")}
        if not tests:
            own[name] = "no tests"
        else:
            try:
                code = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *tests],
                                      cwd=where / "mutants", env=env, capture_output=True, timeout=limit).returncode
                own[name] = "survived" if code == 0 else "killed"
            except subprocess.TimeoutExpired:
                own[name] = "timeout"
        (where / OWN).write_text(json.dumps(own, indent=1))
        print(f"{name}: {own[name]} (on its own)", flush=True)


def _confirm_timeouts(where: Path) -> None:
    """The timed-out mutants of a mutmut run, each run again on its own (_on_their_own)."""
    own = json.loads((where / OWN).read_text()) if (where / OWN).exists() else {}
    _on_their_own(where, [n for n, status in _statuses(where).items() if status == "timeout" and n not in own])


def _rerun(group: str, strings: bool, max_children: int, only=()) -> None:
    """The same mutants again against today's tests: the group's scratch copy keeps its source
    (so its mutants keep their names), takes the project's tests and test selection, and mutmut
    runs again every mutant checked so far that was not killed (a changed test selection makes
    mutmut forget every verdict; the killed ones are kept in CAUGHT_BEFORE). A timeout is run
    again too. mutmut itself only measures which tests reach each function (its stats run);
    each mutant then runs on its own (_on_their_own), out of reach of mutmut's fork."""
    modules, tests = GROUPS[group]
    where = SCRATCH / (group + ("-strings" if strings else ""))
    statuses = _statuses(where)
    before = where / CAUGHT_BEFORE
    again = set(json.loads(before.read_text())["rerun"]) if before.exists() else set()   # an interrupted rerun's
    caught = sorted(n for n, status in statuses.items() if status == "killed")
    names = sorted(n for n, status in statuses.items() if status != "killed" and (status != "not checked" or n in again))
    before.write_text(json.dumps({"caught": caught, "rerun": names}))
    (where / OWN).unlink(missing_ok=True)
    for name in COPIED[1:]:
        shutil.rmtree(where / name, ignore_errors=True)
        shutil.copytree(ROOT / name, where / name, ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    (where / "pyproject.toml").write_text(_pyproject(modules, tests, strings))
    _mutmut_run(where, max_children, [NOTHING])         # the stats of today's tests only
    _on_their_own(where, [n for n in names if not only or n in only])     # the others: "not rerun"


def _mutant_changes(where: Path) -> dict[str, tuple]:
    """mutant name -> (its function, the lines it changes, the lines it writes), read from the
    scratch copy's mutated sources: mutmut 3 writes each mutant as a function of its own beside
    the original (``x_NAME__mutmut_orig``), so the change is the difference of the two."""
    changes = {}
    for path in (where / "mutants" / PKG).rglob("*.py"):
        text = path.read_text()
        lines = text.splitlines()
        module = ".".join(path.relative_to(where / "mutants" / "src").with_suffix("").parts)
        defs = {node.name: "\n".join(lines[node.lineno - 1: node.end_lineno]) for node in ast.walk(ast.parse(text))
                if isinstance(node, ast.FunctionDef) and "__mutmut_" in node.name}
        for name, source in defs.items():
            base, _, number = name.rpartition("__mutmut_")
            original = defs.get(f"{base}__mutmut_orig")
            if number == "orig" or original is None:
                continue
            diff = list(difflib.unified_diff(original.splitlines(), source.replace(name, f"{base}__mutmut_orig").splitlines(),
                                             n=0, lineterm=""))[2:]
            changes[f"{module}.{name}"] = (base, tuple(line[1:].strip() for line in diff if line.startswith("-")),
                                           tuple(line[1:].strip() for line in diff if line.startswith("+")))
    return changes


def _carry(where: Path, earlier: Path, also=()) -> None:
    """The mutants of an earlier scratch copy's run (``earlier``: its caught and its survivors),
    found in this copy's code by the change they make, and the mutants ``also`` (the
    counterparts of rewritten lines, named by hand), each run on its own against this copy's
    tests (as _on_their_own, verdicts in CARRIED: they do not join this copy's counts). A mutant
    whose lines are gone from the code or rewritten is listed as such."""
    old, new = _mutant_changes(earlier), _mutant_changes(where)
    by_change = {change: name for name, change in new.items()}
    statuses = {n: s for n, s in _statuses(earlier).items() if s != "not checked"}
    carried = {}
    for name, status in sorted(statuses.items()):
        here = by_change.get(old[name])
        carried[name] = {"before": status, "now": here}
    carried |= {f"(today's) {name}": {"before": "named by hand", "now": name} for name in also}   # names repeat
    found = [entry["now"] for entry in carried.values() if entry["now"]]
    saved = where / OWN
    kept = saved.read_text() if saved.exists() else None
    saved.unlink(missing_ok=True)
    _on_their_own(where, found)
    verdicts = json.loads(saved.read_text()) if saved.exists() else {}
    saved.unlink(missing_ok=True)
    if kept is not None:
        saved.write_text(kept)
    for name, entry in carried.items():
        entry["verdict"] = verdicts.get(entry["now"], "its lines gone from the code or rewritten")
        print(f"{name}: {entry['before']} -> {entry['now'] or '-'}: {entry['verdict']}")
    (where / CARRIED).write_text(json.dumps(carried, indent=1))


def _counts(where: Path) -> dict:
    """Mutants per module and status, from ``mutmut results --all true``."""
    counts, survivors = {}, []
    for mutant, status in _statuses(where).items():
        name = mutant.rsplit("__mutmut_", 1)[0]
        module = name.rsplit(".", 1)[0] if "." in name else name
        module = re.sub(r"\.x[ǁ_].*$", "", module)
        counts.setdefault(module, {}).setdefault(status, 0)
        counts[module][status] += 1
        if status not in DETECTED and status != "not checked":
            survivors.append(f"{mutant}: {status}")
    return {"modules": counts, "not_killed": survivors}


def _rate(statuses: dict) -> tuple[int, int, float]:
    """(caught, checked, caught / checked): mutants not yet run ('not checked') left out."""
    checked = sum(n for status, n in statuses.items() if status != "not checked")
    caught = sum(statuses.get(status, 0) for status in DETECTED)
    return caught, checked, caught / checked if checked else float("nan")


def _counts_of(where: Path) -> dict:
    try:
        return _counts(where)
    except subprocess.CalledProcessError:
        return json.loads((where / "summary.json").read_text()) if (where / "summary.json").exists() else {"modules": {}}


def report() -> None:
    """Per module: caught / checked mutants, the rate, and every status's count."""
    for where in sorted(p for p in SCRATCH.glob("*") if (p / "mutants").exists()):
        data = _counts_of(where)
        for module, statuses in sorted(data["modules"].items()):
            caught, checked, rate = _rate(statuses)
            total = sum(statuses.values())
            print(f"{where.name:16s} {module:40s} {caught:4d}/{checked:<4d} {100 * rate:5.1f} %  "
                  f"(of {total})  {dict(sorted(statuses.items()))}")


def _mutmut_run(where: Path, max_children: int, names=()) -> None:
    subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children", str(max_children), *names],
                   cwd=where, check=False)


def _sample(where: Path, size: int, seed: int = 11) -> list[str]:
    """A random sample (fixed seed) of at most ``size`` not-yet-checked mutants of each module."""
    out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"], cwd=where,
                         capture_output=True, text=True, check=True).stdout
    by_module: dict[str, list[str]] = {}
    for line in out.splitlines():
        m = re.match(r"\s*((\S+?)\.x[ǁ_]\S*__mutmut_\d+): not checked$", line)
        if m:
            by_module.setdefault(m.group(2), []).append(m.group(1))
    rng = random.Random(seed)
    return sorted(name for names in by_module.values() for name in rng.sample(names, min(size, len(names))))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("groups", nargs="*", help="default: all, in this order: " + " ".join(GROUPS))
    parser.add_argument("--max-children", type=int, default=2, help="mutants run at once (default 2)")
    parser.add_argument("--strings", action="store_true", help="keep mutmut's string-literal mutants")
    parser.add_argument("--report", action="store_true", help="only print the table of earlier runs")
    parser.add_argument("--sample", type=int, default=0, metavar="N",
                        help="run a random sample of N mutants per module (fixed seed) instead of all")
    parser.add_argument("--keep", action="store_true", help="keep the group's scratch copy as it is (resume a run)")
    parser.add_argument("--only", nargs="+", default=(), metavar="NAME",
                        help="with --rerun: run only these of the mutants to rerun (the others count as not rerun); "
                             "with --carry: run these too")
    parser.add_argument("--confirm", action="store_true",
                        help="only run the tests of the group's timed-out mutants again, each in a process of its own")
    parser.add_argument("--carry", type=Path, metavar="DIR",
                        help="run the mutants of an earlier scratch copy's run (DIR) that today's code still holds")
    parser.add_argument("--rerun", action="store_true",
                        help="run the mutants checked so far again against today's tests (before/after a test change)")
    args = parser.parse_args()
    unknown = sorted(set(args.groups) - set(GROUPS))
    if unknown:
        parser.error(f"unknown group(s) {', '.join(unknown)}; known: {', '.join(GROUPS)}")
    if not args.report:
        for group in args.groups or GROUPS:
            where = SCRATCH / (group + ("-strings" if args.strings else ""))
            if args.carry:
                _carry(where, args.carry, args.only)
                continue
            if args.confirm:
                _confirm_timeouts(where)
                (where / "summary.json").write_text(json.dumps(_counts(where), indent=1))
                continue
            if args.rerun:
                _rerun(group, args.strings, args.max_children, args.only)
                (where / "summary.json").write_text(json.dumps(_counts(where), indent=1))
                continue
            if not (args.keep and (where / "mutants").exists()):
                where = _prepare(group, args.strings)
            if args.sample:
                if not (where / "mutants" / "mutmut-stats.json").exists():
                    _mutmut_run(where, args.max_children, [NOTHING])     # generate the mutants and the stats only
                _mutmut_run(where, args.max_children, _sample(where, args.sample))
            else:
                _mutmut_run(where, args.max_children)
            _confirm_timeouts(where)
            (where / "summary.json").write_text(json.dumps(_counts(where), indent=1))
    report()


if __name__ == "__main__":
    main()
