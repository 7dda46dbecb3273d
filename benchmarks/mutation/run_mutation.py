"""Mutation testing of the rover simulator, the config builder, the results writer and the CLI.

Runs mutmut (``pip install "terramech[mutation]"``) with the configuration in
pyproject.toml ``[tool.mutmut]`` on the chosen modules, then prints the kill ratio per
module and overall and lists the surviving mutants.  Run it from the repository root:

    python benchmarks/mutation/run_mutation.py                 # everything below, ~30-40 min on 2 cores
    python benchmarks/mutation/run_mutation.py sim results     # some of the scopes
    python benchmarks/mutation/run_mutation.py --report        # the figures of the last run again

Scopes: one module of terramech.sim (``control``, ``dynamics``, ``simulation``,
``terrain``, ``torques``, ``vehicle``; ``sim`` for all six), ``results`` (sim/results.py),
one module of the config package (``config.schema``, ``config.messages``, ``config.checks``,
``config.reading``, ``config.writing``, ``config.builder``; ``config`` for all six), one
module of the CLI (``cli.main`` is its ``__init__``, ``cli.run``, ``cli.wheel``, ...; ``cli``
for all); ``all`` is every scope.  The numba kernel (sim/kernel.py) is never mutated:
mutmut replaces every function by a trampoline that picks the mutant at call time, and
compiled @njit code cannot call such a Python function; the kernel is audited by
hand-planted mutants instead.  sim/batch.py (the kernel's packing) is not reported here
either, and the figures (terramech/plotting) are not mutated.

mutmut works in ./mutants (a copy of the sources, one trampoline per function); it
keeps its results there, so a second run only tests mutants it has not seen.
``--fresh`` deletes it first.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# mutmut names a mutant module.function__mutmut_N (methods: module.xǁClassǁmethod__mutmut_N)
SIM_MODULES = ("control", "dynamics", "simulation", "terrain", "torques", "vehicle")
CONFIG_MODULES = ("schema", "messages", "checks", "reading", "writing", "builder")
CLI_MODULES = ("main", "run", "scenarios", "plot", "soils", "wheel", "rig", "gradeability", "sweep", "montecarlo")
SCOPES = {
    **{module: [f"terramech.sim.{module}.*"] for module in SIM_MODULES},
    "results": ["terramech.sim.results.*"],
    **{f"config.{module}": [f"terramech.config.{module}.*"] for module in CONFIG_MODULES},
    # the package's own __init__ (main, the parser): its mutants are terramech.cli.x_NAME / terramech.cli.xǁCLASSǁ
    **{f"cli.{module}": [f"terramech.cli.{module}.*"] if module != "main" else ["terramech.cli.x*"]
       for module in CLI_MODULES},
}
GROUPS = {"sim": list(SIM_MODULES), "config": [f"config.{m}" for m in CONFIG_MODULES],
          "cli": [f"cli.{m}" for m in CLI_MODULES]}
GROUPS["all"] = [*SIM_MODULES, "results", *GROUPS["config"], *GROUPS["cli"]]
# modules of terramech.sim that are not mutated (see the module docstring)
NOT_MUTATED = ("terramech.sim.kernel.", "terramech.sim.batch.")


def mutmut(*args, check=True, capture=False):
    command = [sys.executable, "-m", "mutmut", *args]
    print("$", " ".join(command[2:]), flush=True)
    return subprocess.run(command, cwd=ROOT, check=check, text=True,
                          stdout=subprocess.PIPE if capture else None)


def statuses(patterns):
    """{mutant name: status} of the mutants matching ``patterns`` (from ``mutmut results --all``)."""
    import fnmatch

    out = mutmut("results", "--all", "true", capture=True, check=False).stdout
    found = {}
    for line in out.splitlines():
        match = re.match(r"\s+(\S+): (.+)$", line)
        if match and any(fnmatch.fnmatch(match[1], p) for p in patterns) and not match[1].startswith(NOT_MUTATED):
            found[match[1]] = match[2].strip()
    return found


def report(scopes, elapsed=None):
    rows, survivors, totals = [], [], Counter()
    for scope in scopes:
        found = statuses(SCOPES[scope])
        count = Counter(found.values())
        killed = count["killed"] + count["timeout"]          # a mutant that hangs the tests is caught
        tested = sum(count.values()) - count["skipped"] - count["not checked"]
        rows.append((scope, killed, tested, count))
        totals += count
        survivors += [(name, status) for name, status in found.items()
                      if status not in ("killed", "timeout", "skipped", "not checked")]
    print()
    print(f"{'scope':<16} {'killed':>7} {'of':>5}  ratio   (survived, no tests, suspicious)")
    for scope, killed, tested, count in rows:
        ratio = killed / tested if tested else float("nan")
        print(f"{scope:<16} {killed:>7} {tested:>5}  {100 * ratio:5.1f} %  "
              f"({count['survived']}, {count['no tests']}, {count['suspicious']})")
    killed = totals["killed"] + totals["timeout"]
    tested = sum(totals.values()) - totals["skipped"] - totals["not checked"]
    if tested:
        print(f"{'all':<16} {killed:>7} {tested:>5}  {100 * killed / tested:5.1f} %")
    if elapsed is not None:
        print(f"wall time {elapsed / 60:.1f} min")
    if survivors:
        print("\nsurvivors (mutmut show NAME for the diff):")
        for name, status in sorted(survivors):
            print(f"  {status:<10} {name}")
    summary = {"scopes": {s: {"killed": k, "tested": t, **c} for s, k, t, c in rows},
               "killed": killed, "tested": tested, "survivors": sorted(n for n, _ in survivors),
               "wall_time_s": elapsed}
    (ROOT / "mutants" / "terramech-mutation.json").write_text(json.dumps(summary, indent=2) + "\n",
                                                             encoding="utf-8")
    return killed, tested


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scopes", nargs="*", metavar="SCOPE",
                        help=f"what to mutate: {', '.join(SCOPES)}, or the groups sim (its six modules) "
                             "and all (default)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2, help="mutants tested at once")
    parser.add_argument("--fresh", action="store_true", help="delete ./mutants (earlier results) first")
    parser.add_argument("--report", action="store_true", help="only print the figures of the last run")
    args = parser.parse_args(argv)
    scopes = [scope for name in (args.scopes or ["all"]) for scope in GROUPS.get(name, [name])]
    unknown = [s for s in scopes if s not in SCOPES]
    if unknown:
        parser.error(f"unknown scope {unknown[0]!r}; choose from {', '.join([*GROUPS, *SCOPES])}")
    try:
        import mutmut as _  # noqa: F401
    except ImportError:
        print('run_mutation.py: error: mutmut is not installed (pip install "terramech[mutation]")',
              file=sys.stderr)
        return 2
    if not args.report:
        if args.fresh and (ROOT / "mutants").exists():
            shutil.rmtree(ROOT / "mutants")
        patterns = [p for scope in scopes for p in SCOPES[scope]]
        start = time.perf_counter()
        # a mutant that fails is the point; mutmut's own exit status says nothing about the kill ratio
        mutmut("run", "--max-children", str(args.jobs), *patterns, check=False)
        elapsed = time.perf_counter() - start
    else:
        elapsed = None
    killed, tested = report(scopes, elapsed)
    return 0 if tested else 1


if __name__ == "__main__":
    sys.exit(main())
