"""``terramech soils``: the bundled soil presets, their values and their sources."""

from __future__ import annotations

import json
import math

__all__ = ["register", "run"]

MISSING = "-"
MISSING_NOTE = (f'{MISSING} : the source gives no value; pass one to terramech wheel, e.g. '
                '--unit-weight "VALUE N/m^3" or --shear-modulus "VALUE m"')

# (attribute, column title, unit) in the order of the table.
_COLUMNS = (
    ("n", "n", "-"),
    ("k_c", "k_c", "N/m^(n+1)"),
    ("k_phi", "k_phi", "N/m^(n+2)"),
    ("cohesion", "c", "Pa"),
    ("friction_angle", "phi", "deg"),
    ("unit_weight", "gamma", "N/m^3"),
    ("shear_modulus", "K", "m"),
)


def register(subparsers) -> None:
    """Add ``terramech soils`` to the command line."""
    parser = subparsers.add_parser(
        "soils",
        help="list the soil presets",
        description=("List the bundled soil presets (for `terramech wheel --soil NAME`): exponent of sinkage n, "
                     "moduli k_c and k_phi, cohesion c, friction angle phi, unit weight gamma, coefficient of "
                     "soil slip K, and the source of each set."),
    )
    parser.add_argument("--json", action="store_true",
                        help="print a JSON list of objects (SI units, friction angle in rad and deg, null if missing)")
    parser.set_defaults(handler=run)


def _cell(value) -> str:
    if value is None:
        return MISSING
    if float(value).is_integer() and abs(value) < 1e9:
        return str(int(value))
    return f"{value:.4g}"


def _value(preset, attribute):
    value = getattr(preset, attribute)
    if attribute == "friction_angle":
        return round(math.degrees(value), 10)  # the catalogue stores degrees; undo the float noise
    return value


def preset_records(presets) -> list[dict]:
    """One JSON-ready dict per preset, SI (``friction_angle`` in rad, plus ``friction_angle_deg``)."""
    records = []
    for preset in presets.values():
        records.append({
            "name": preset.name,
            "n": preset.n,
            "k_c": preset.k_c,
            "k_phi": preset.k_phi,
            "cohesion": preset.cohesion,
            "friction_angle": preset.friction_angle,
            "friction_angle_deg": _value(preset, "friction_angle"),
            "unit_weight": preset.unit_weight,
            "shear_modulus": preset.shear_modulus,
            "source": preset.source,
        })
    return records


def format_table(presets) -> str:
    """The text table of ``terramech soils``."""
    header = ["name"] + [title for _, title, _ in _COLUMNS]
    units = [""] + [f"[{unit}]" for _, _, unit in _COLUMNS]
    rows = [[p.name] + [_cell(_value(p, attr)) for attr, _, _ in _COLUMNS] for p in presets.values()]
    widths = [max(len(r[i]) for r in [header, units, *rows]) for i in range(len(header))]

    def line(cells):
        first = cells[0].ljust(widths[0])
        rest = "  ".join(c.rjust(w) for c, w in zip(cells[1:], widths[1:]))
        return f"{first}  {rest}".rstrip()

    lines = [line(header), line(units)]
    lines += [line(r) for r in rows]
    if any(MISSING in r[1:] for r in rows):
        lines += ["", MISSING_NOTE]
    lines += ["", "sources"]
    lines += [f"  {p.name}: {p.source}" for p in presets.values()]
    return "\n".join(lines)


def run(args) -> int:
    """Handler of ``terramech soils``."""
    from ..soil import soil_presets

    presets = soil_presets()
    if args.json:
        print(json.dumps(preset_records(presets), indent=2))
    else:
        print(format_table(presets))
    return 0
