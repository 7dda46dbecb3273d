"""``terramech scenarios [--json]``: the built-in scenarios."""

from __future__ import annotations

import json
import tomllib

from ..config import builtin_scenarios

__all__ = ["register"]


def register(subparsers):
    parser = subparsers.add_parser("scenarios", help="list the built-in scenarios",
                                   description="List the built-in scenarios of 'terramech run'.")
    parser.add_argument("--json", action="store_true", help="print a JSON list of the scenario names")
    parser.set_defaults(handler=handle)


def handle(args) -> int:
    scenarios = builtin_scenarios()
    if args.json:
        print(json.dumps(list(scenarios)))
        return 0
    for name, path in scenarios.items():
        meta = tomllib.loads(path.read_text(encoding="utf-8")).get("scenario", {})
        print(f"{name}\n    {meta.get('description', '')}")
        for source in meta.get("sources", []):
            print(f"    source: {source}")
    return 0
