"""``terramech run [SCENARIO] [--out DIR] [--set KEY=VALUE ...]``: the rover simulation, the main job."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..run import DEFAULT_SCENARIO, run_scenario

__all__ = ["register"]


def register(subparsers):
    parser = subparsers.add_parser(
        "run", help="simulate a rover on a scenario (default: the Apollo 15 LRV-class traverse)",
        description="Simulate a rover driving a scenario: a built-in name (see 'terramech scenarios'), "
                    "a TOML file, or a results directory (its config.toml is run again).")
    parser.add_argument("scenario", nargs="?", default=DEFAULT_SCENARIO, metavar="SCENARIO",
                        help=f"built-in scenario name or TOML file (default: {DEFAULT_SCENARIO})")
    parser.add_argument("--out", metavar="DIR", help="results directory (default: terramech-out/SCENARIO)")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help='override a config key by its dotted name, e.g. --set simulation.time_step="5 ms"')
    parser.add_argument("--no-plots", action="store_true", help="do not draw the PNG plots")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON instead of a table")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.set_defaults(handler=handle)


def handle(args) -> int:
    from tqdm import tqdm

    name = _scenario_name(args.scenario)
    out = Path(args.out) if args.out else Path("terramech-out") / name
    show = not args.quiet and sys.stderr.isatty()
    bar = None

    def progress(fraction):
        nonlocal bar
        if bar is None:  # first called once the config is valid: an error never follows a bar
            bar = tqdm(total=100, desc=f"terramech run {name}", unit="%", disable=not show, file=sys.stderr,
                       bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}{postfix}")
        bar.n = round(100 * fraction)
        bar.refresh()

    outcome = None
    try:
        try:
            outcome = run_scenario(args.scenario, args.overrides, out, progress=progress,
                                   plots=not args.no_plots)
        finally:
            if bar is not None:
                if outcome is not None:  # the bar ends where the rover did, and says why
                    bar.set_postfix_str(f"{outcome['summary']['termination']} at "
                                        f"{outcome['summary']['distance']:.4g} m", refresh=True)
                bar.close()
    except KeyboardInterrupt:
        print(f"terramech run: interrupted; nothing written to {out}", file=sys.stderr)
        return 130
    except OSError as error:  # the results directory cannot be written
        print(f"terramech run: error: cannot write {out}: {error.strerror or error}", file=sys.stderr)
        return 1
    summary = outcome["summary"]
    if args.json:
        print(json.dumps({key: summary[key] for key in summary if key != "energy_balance"}, indent=2))
    else:
        print(format_summary(outcome["config"].scenario.name, summary, outcome["out"]))
    if summary["newton_capped_steps"]:
        print(f"terramech run: note: {summary['newton_capped_steps']} steps stopped at the Newton iteration cap "
              "before converging (raise simulation.newton_max_iterations or shorten simulation.time_step)",
              file=sys.stderr)
    for note in outcome["notes"]:
        print(f"terramech run: {note}", file=sys.stderr)
    return 0


def _scenario_name(scenario: str) -> str:
    """The ``[scenario] name`` of a built-in, file or results directory, for the default --out.

    Falls back to the file's stem when the file cannot be read; the run itself then
    reports what is wrong.
    """
    import re
    import tomllib

    from ..config import scenario_path

    try:
        path = scenario_path(scenario)
        name = str(tomllib.loads(path.read_text(encoding="utf-8"))["scenario"]["name"])
    except Exception:  # noqa: BLE001 - any unreadable file: the run reports it properly
        path = Path(scenario)
        name = path.stem if path.suffix == ".toml" else path.name
    return re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip(".-") or "run"


def _fmt(value, unit="", digits=4):
    if value is None:
        return "-"
    return f"{value:.{digits}g} {unit}".rstrip()


def format_summary(name: str, s: dict, out) -> str:
    """The summary table printed by ``terramech run``."""
    rows = [
        ("scenario", name),
        ("termination", s["termination"]),
        ("distance", _fmt(s["distance"], "m")),
        ("duration", _fmt(s["duration"], "s")),
        ("energy (battery)", _fmt(s["energy"] / 1e3, "kJ") + f"  ({s['energy'] / 3.6e6:.3g} kWh)"),
        ("energy per distance", _fmt(s["energy_per_distance"], "J/m")),
        ("max sinkage", _fmt(1e3 * s["max_sinkage"], "mm")),
        ("mean slip", _fmt(s["mean_slip"])),
        ("regimes (wheel-time)", ", ".join(f"{k} {100 * v:.1f} %" for k, v in s["regime_fraction"].items())),
        ("motor-limited", f"{100 * s['motor_limited_fraction']:.1f} % of driven wheel-time"),
        ("safe load exceeded", f"{s['safe_load_exceeded']} wheel-steps"),
        ("stuck at", _fmt(s["stuck_position"], "m")),
        ("energy balance error", f"{100 * s['energy_balance']['residual_fraction']:.3f} % of motor work"),
    ]
    if out is not None:
        rows.append(("results", str(out)))
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{width}}  {v}" for k, v in rows)
