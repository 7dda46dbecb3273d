"""``terramech scenarios [--json] [--show NAME]``: the built-in scenarios."""

from __future__ import annotations

import json
import tomllib

from ..config import builtin_scenarios
from ..errors import suggest

__all__ = ["register"]


def register(subparsers):
    parser = subparsers.add_parser("scenarios", help="list the built-in scenarios",
                                   description="List the built-in scenarios of 'terramech run', or print one "
                                               "of them as TOML to start a scenario of your own from.")
    parser.add_argument("--json", action="store_true", help="print a JSON list of the scenario names")
    parser.add_argument("--show", metavar="NAME",
                        help="print the TOML file of a built-in scenario (e.g. --show apollo15-traverse > mine.toml)")
    parser.set_defaults(handler=handle)


def handle(args) -> int:
    from . import UsageError

    scenarios = builtin_scenarios()
    if args.show is not None:
        if args.show not in scenarios:
            hint = suggest(args.show, scenarios) or ";"
            raise UsageError(f"terramech scenarios: error: --show {args.show!r} is not a built-in scenario{hint} "
                             f"built-in: {', '.join(scenarios)}")
        print(scenarios[args.show].read_text(encoding="utf-8"), end="")
        return 0
    if args.json:
        print(json.dumps(list(scenarios)))
        return 0
    for name, path in scenarios.items():
        meta = tomllib.loads(path.read_text(encoding="utf-8")).get("scenario", {})
        print(f"{name}\n    {meta.get('description', '')}")
        for source in meta.get("sources", []):
            print(f"    source: {source}")
    return 0
