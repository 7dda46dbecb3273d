"""``terramech gradeability [SCENARIO] [--set KEY=VALUE ...]``: the steepest slope a rover climbs."""

from __future__ import annotations

import json
import math

from ..gradeability import DEFAULT_SCENARIO

__all__ = ["register", "run"]


def register(subparsers) -> None:
    """Add ``terramech gradeability`` to the command line."""
    parser = subparsers.add_parser(
        "gradeability",
        help="the steepest constant slope a scenario's rover climbs at steady speed",
        description=(
            "The steepest constant slope the scenario's rover climbs at a steady speed on its soil: every "
            "wheel's thrust (the soil's most, H at slip 1, or the motor's stall torque over the radius, "
            "whichever is less) against its motion resistance plus m g sin(slope), with the loads moved to the "
            "rear axle by the climb. Says whether the soil's traction or the motor binds. With the Wong-Reece "
            "model (the scenario's [model] or --model wong-reece) a wheel gives its largest drawbar pull up to "
            "the slip where the soil's torque reaches the motor's stall torque, less its rolling friction."),
        epilog="Bad values exit with status 2 and one line naming the key or option.")
    parser.add_argument("scenario", nargs="?", default=DEFAULT_SCENARIO, metavar="SCENARIO",
                        help=f"built-in scenario name or TOML file (default: {DEFAULT_SCENARIO})")
    parser.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                        help='override a config key by its dotted name, e.g. --set rover.mass="900 kg"')
    parser.add_argument("--soil-zone", default="0", metavar="INDEX",
                        help="the soil zone (terrain.soil.INDEX) to climb on (default: %(default)s, the first)")
    parser.add_argument("--json", action="store_true", help="print one JSON object (SI, radians) instead of a table")
    _add_model_options(parser)
    parser.add_argument("--plot", metavar="FILE.png", help="also draw available and required drawbar pull "
                                                            "against slope")
    parser.set_defaults(handler=run)


def _add_model_options(parser) -> None:
    """--model, --bulldozing and the Wong-Reece options of ``terramech wheel``: they change the scenario's [model]."""
    import argparse

    from .wheel import add_model_options

    add_model_options(parser)
    group = next(g for g in parser._action_groups if (g.title or "").startswith("model"))
    group.title = "model (default: the scenario's [model] section; these change it)"
    group.add_argument("--bulldozing", action=argparse.BooleanOptionalAction, default=None,
                       help="white paper: the front axle's wheels bulldoze, eq. 17 (default: [model] bulldozing, on)")


_MODEL_DESTS = ("model", "bulldozing", "a0", "a1", "rear_angle", "sinkage_exponent_slope", "lyasko", "grouser_factor")


def wheel_model(args):
    """The WheelModel of the scenario's [model] changed by the command line's options; None if none is given."""
    from ..config import load_scenario
    from .wheel import wheel_model as from_options

    if all(getattr(args, dest, None) is None for dest in _MODEL_DESTS):
        return None
    config, _ = load_scenario(args.scenario, list(args.overrides))
    return from_options(args, base=config.model.wheel_model())


def _zone(text: str) -> int:
    from . import UsageError

    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0 or str(value) != text.strip():
        raise UsageError(f"terramech gradeability: error: --soil-zone {text!r} must be a whole number >= 0 "
                         "(0 is the first [[terrain.soil]] zone)")
    return value


def run(args) -> int:
    """Handler of ``terramech gradeability``."""
    from ..errors import ParameterError
    from ..gradeability import gradeability
    from . import UsageError
    from .wheel import _MODEL_OPTIONS, _reword, refuse_empty_paths

    refuse_empty_paths(args, "gradeability", ("plot",))
    zone = _zone(args.soil_zone)
    model = wheel_model(args)
    try:
        result = gradeability(args.scenario, args.overrides, soil_zone=zone, model=model)
    except ParameterError as error:
        if error.field in {dest for dest, _, _ in _MODEL_OPTIONS}:
            raise _reword(error, args) from None
        if error.field != "soil_zone":
            raise
        raise UsageError(f"terramech gradeability: error: --soil-zone {args.soil_zone!r}: "
                         f"{str(error).split(': ', 1)[1]}") from None
    if args.plot:
        _plot(result, args)
    if args.json:
        print(json.dumps(result.as_dict(), indent=2))
    else:
        print(format_report(result))
        if args.plot:
            print(f"\nplot: {args.plot}")
    return 0


def _limit(angle, assumption) -> str:
    if angle is None:
        return f"none below 89 deg ({assumption})"
    return f"{math.degrees(angle):.3f} deg ({assumption})"


def format_report(result) -> str:
    """The table printed by ``terramech gradeability``."""
    model = result.model
    if model.get("wheel") == "wong-reece":
        described = ("Wong-Reece, " + ", ".join(
            f"{k} = {math.degrees(v):g} deg" if k == "rear_angle" else
            f"{k} = {str(v).lower()}" if isinstance(v, bool) else f"{k} = {v:g}"
            for k, v in model.items() if k != "wheel"))
    else:
        described = f"white paper, bulldozing {'on (front axle)' if model.get('bulldozing', True) else 'off'}"
    rows = [
        ("scenario", result.scenario),
        ("model", described),
        ("soil", f"{result.soil} (terrain.soil.{result.soil_zone})"),
        ("rover", f"m = {result.mass:g} kg, g = {result.gravity:g} m/s^2, weight {result.mass * result.gravity:.5g} N"),
        ("max slope", f"{result.max_slope_deg:.3f} deg ({result.max_slope:.5f} rad, grade "
                      f"{100 * math.tan(result.max_slope):.1f} %)"),
        ("limited by", result.limited_by),
        ("soil limit only", _limit(result.traction_limit_slope, "an unlimited motor")),
        ("motor limit only", _limit(result.motor_limit_slope, "unlimited traction")),
        ("tips over at", _limit(result.tip_over_slope, "static, pitching about the rear axle")),
    ]
    width = max(len(k) for k, _ in rows)
    lines = [f"{k:<{width}}  {v}" for k, v in rows]
    for note in result.notes:
        lines.append(f"note: {note}")
    if result.max_slope < 0.0 and not result.notes:
        lines.append("note: the rover cannot drive on level ground here; it moves only down slopes steeper "
                     f"than {-result.max_slope_deg:.3f} deg")
    lines.append("")
    lines.append("at the max slope, per wheel [N]:")
    if model.get("wheel") == "wong-reece":
        lines[-1] = "at the max slope, per wheel [N] (R: the model's resistance at the wheel's slip + c_f W; " \
                    "F_t(max): at the slip of the largest pull):"
        lines.append(f"  {'wheel':<12} {'load W':>9} {'resist. R':>10} {'F_t(max)':>9} {'T_stall/r':>10} "
                     f"{'thrust':>9} {'slip':>7} {'s*':>7}  limit")
        for w in result.wheels:
            stall = "-" if w["stall_slip"] is None else f"{w['stall_slip']:.4f}"
            lines.append(f"  {w['name']:<12} {w['normal_load']:>9.2f} {w['motion_resistance']:>10.2f} "
                         f"{w['max_tractive_force']:>9.2f} {w['motor_thrust']:>10.2f} {w['available_thrust']:>9.2f} "
                         f"{w['slip']:>7.4f} {stall:>7}  {w['limited_by']}")
        return "\n".join(lines)
    header = f"  {'wheel':<12} {'load W':>9} {'resist. R':>10} {'H(1)':>9} {'T_stall/r':>10} {'thrust':>9}  limit"
    lines.append(header)
    for w in result.wheels:
        lines.append(f"  {w['name']:<12} {w['normal_load']:>9.2f} {w['motion_resistance']:>10.2f} "
                     f"{w['max_tractive_force']:>9.2f} {w['motor_thrust']:>10.2f} {w['available_thrust']:>9.2f}  "
                     f"{w['limited_by']}")
    return "\n".join(lines)


def _plot(result, args) -> None:
    from .. import plotting
    from . import UsageError

    try:
        result.plot(args.plot)
    except ImportError as error:
        if str(error) != plotting.MISSING_MATPLOTLIB:
            raise
        raise UsageError("terramech gradeability: error: --plot needs matplotlib, which is not installed; "
                         'pip install "terramech[plot]"') from None
    except ValueError as error:
        raise UsageError(f"terramech gradeability: error: --plot {error}") from None
    except OSError as error:
        reason = error.strerror or str(error)
        raise UsageError(f"terramech gradeability: error: --plot {args.plot!r}: cannot write the plot: "
                         f"{reason}") from None
