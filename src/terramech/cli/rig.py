"""``terramech rig``: a single-wheel test rig, one wheel on one soil swept through slip.

The wheel and soil options are those of ``terramech wheel`` (the same flags, defaults
and unit strings: its parser is the one source of them); ``--load`` may be repeated,
one curve per load, and the slip runs from -1 to 1 in ``--points`` steps.
"""

from __future__ import annotations

import argparse
import copy
import csv
import json
import math
import sys

from ..errors import ParameterError
from ..units import to_si
from . import wheel as wheel_cli

__all__ = ["register", "run"]

# Rows of the printed table per load: every k-th slip of the sweep, about this many.
TABLE_ROWS = 21
# Options of `terramech wheel` that `terramech rig` takes as they are (the groups "wheel" and
# "soil" whole, and these of "load and motion").
_SHARED_STATE_OPTIONS = ("bulldozing", "braked")


def _wheel_parser():
    """The parser of ``terramech wheel``, built by its own module."""
    from . import ArgumentParser

    holder = ArgumentParser(prog="terramech", add_help=False)
    wheel_cli.register(holder.add_subparsers(parser_class=ArgumentParser))
    return next(action for action in holder._actions
                if isinstance(action, argparse._SubParsersAction)).choices["wheel"]


def _copy_options(source, target):
    """Give ``target`` the wheel, soil and model option groups of ``source`` and its --bulldozing, --braked.

    Returns the new "load and sweep" group (holding the last two) for the rig's own options.
    """
    for group in source._action_groups:
        title = group.title or ""
        if title.startswith(("wheel", "soil", "model")):
            copied = target.add_argument_group(title, group.description)
            for action in group._group_actions:
                copied._add_action(copy.copy(action))
    state = target.add_argument_group("load and sweep")
    for action in source._actions:
        if action.dest in _SHARED_STATE_OPTIONS:
            state._add_action(copy.copy(action))
    return state


def register(subparsers) -> None:
    """Add ``terramech rig`` to the command line."""
    parser = subparsers.add_parser(
        "rig",
        help="sweep one wheel through slip at fixed loads (a single-wheel test rig)",
        description=(
            "A single-wheel test rig: hold a wheel at one or more normal loads on a soil and sweep the slip "
            "from -1 to 1. Reports drawbar pull DP, drawbar-pull coefficient DP/W, tractive force H, motion "
            "resistance R, driving torque T = r H, sinkage and tractive efficiency (DP / H)(1 - s), and marks the "
            "self-propelled slip (DP = 0) and the slip of peak efficiency. The wheel and soil options are those "
            "of `terramech wheel`; --model wong-reece sweeps the Wong-Reece model instead (T its shear's moment, "
            "efficiency DP (1 - s) r / T). With no options: an Apollo LRV wheel on the paper's lunar soil at "
            "283.5 N."),
        epilog="Bad values exit with status 2 and one line naming the option.",
    )
    state = _copy_options(_wheel_parser(), parser)
    state.add_argument("--load", action="append", metavar="FORCE",
                       help=f"normal load W on the wheel, > 0; repeat for one curve per load "
                            f"(default: {wheel_cli.LRV_WHEEL_LOAD})")
    state.add_argument("--points", default="201", metavar="COUNT",
                       help="slips of the sweep, evenly from -1 to 1 (default: %(default)s, steps of 0.01)")
    output = parser.add_argument_group("output")
    output.add_argument("--json", action="store_true",
                        help="print one JSON object (SI) with a list 'curves', one per load")
    output.add_argument("--csv", metavar="FILE.csv", help="also write every point as CSV (one row per load and slip)")
    output.add_argument("--plot", metavar="FILE.png",
                        help="also draw DP/W, driving torque and tractive efficiency against slip")
    parser.set_defaults(handler=run)


# --------------------------------------------------------------------------- conversion


def _points(text: str) -> int:
    value = to_si(text, "", field="--points")
    if not float(value).is_integer() or value < 2:
        raise ParameterError(f"--points {text!r} must be a whole number >= 2 (the sweep runs from slip -1 to 1)",
                             field="--points", value=text)
    if value > 10_000_000:
        raise ParameterError(f"--points {text!r} is more than 10000000; the curves would not fit in memory",
                             field="--points", value=text)
    return int(value)


def build(args):
    """``(wheel, soil, loads, points)`` from parsed arguments; ParameterError names the option."""
    loads_text = args.load or [wheel_cli.LRV_WHEEL_LOAD]
    loads = []
    resistance = None
    for text in loads_text:
        one = copy.copy(args)
        one.load, one.slip = text, "0"
        resistance, load, _ = wheel_cli.build(one)
        if load <= 0.0:
            raise ParameterError(f"--load {text!r}: the rig needs the wheel on the ground; give a load > 0 N",
                                 field="--load", value=text)
        loads.append(load)
    return resistance.wheel, resistance.soil, loads, _points(args.points)


def evaluate(args):
    from ..rig import rig

    wheel, soil, loads, points = build(args)
    model = wheel_cli.wheel_model(args)
    return rig(wheel, soil, loads, points=points, braked=args.braked, model=model)


# --------------------------------------------------------------------------- output


def as_json(result, args) -> dict:
    soil, wheel = result.soil, result.wheel
    data = {
        "curves": result.curves(),
        "soil": {"name": soil.name, **soil.as_dict(), "source": soil.source},
        "wheel": wheel.as_dict(),
        "conditions": {"bulldozing": bool(result.bulldozing), "braked": bool(result.braked)},
        "units": {key: result.units[key] for key in ("normal_load", "slip", *_CSV_FIELDS[2:])},
        "model": result.model.options(),
    }
    if result.model.is_wong_reece:
        del data["conditions"]   # the white paper's bulldozing and braked coefficient: not Wong-Reece options
    return data


_CSV_FIELDS = ("normal_load", "slip", "drawbar_pull", "drawbar_pull_coefficient", "tractive_force",
               "motion_resistance", "driving_torque", "sinkage", "tractive_efficiency")


def write_csv(result, path) -> None:
    """Every point of the sweep, one row per (load, slip), SI; the header has each column's unit."""
    import os
    import uuid
    from pathlib import Path

    path = Path(path)
    temporary = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    try:
        with open(temporary, "x", newline="", encoding="utf-8") as stream:
            writer = csv.writer(stream)
            writer.writerow([f"{name} [{result.units[name]}]" for name in _CSV_FIELDS])
            for i, load in enumerate(result.normal_load):
                columns = [getattr(result, name)[i] for name in _CSV_FIELDS[2:]]
                for j, slip in enumerate(result.slip):
                    writer.writerow([repr(float(load)), repr(float(slip)), *(repr(float(c[j])) for c in columns)])
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def _number(value, digits=6) -> str:
    return f"{float(value):.{digits}g}"


def format_report(result, args) -> str:
    """The human-readable report of ``terramech rig``: one table per load."""
    import numpy as np

    soil, wheel = result.soil, result.wheel
    default_wheel = all(getattr(args, d) == wheel_cli.LRV_WHEEL[d] for d in wheel_cli.LRV_WHEEL) \
        and args.grousers == "0"
    grousers = (f"{wheel.grouser_count} grousers, h_g = {_number(wheel.grouser_height)} m"
                if wheel.has_grousers else "smooth (no grousers)")
    lines = [f"{'Apollo LRV wheel (default)' if default_wheel else 'wheel'}: D = {_number(wheel.diameter)} m, "
             f"b = {_number(wheel.width)} m, r = {_number(wheel.radius)} m, {grousers}, "
             f"c_f = {_number(wheel.rolling_coefficient)} released / {_number(wheel.braked_rolling_coefficient)} "
             "braked"]
    changed = [flag for dest, flag, _ in wheel_cli._SOIL_OPTIONS if getattr(args, dest) is not None]
    lines.append(f"soil: {soil.name}" + (f" with {', '.join(changed)} overridden" if changed else ""))
    wong_reece = result.model.is_wong_reece
    if wong_reece:
        from ..contact import WheelSoilContact

        lines.append(wheel_cli.model_line(result.model.resistance(WheelSoilContact(soil, wheel))))
        lines.append(f"sweep: {result.slip.size} slips from -1 to 1 (negative: braked)")
    else:
        lines.append(f"sweep: {result.slip.size} slips from -1 to 1, "
                     f"bulldozing {'on (leading wheel)' if result.bulldozing else 'off (trailing wheel)'}, "
                     f"brakes {'engaged' if result.braked else 'released'}")
    rows = np.unique(np.round(np.linspace(0, result.slip.size - 1, min(TABLE_ROWS, result.slip.size))).astype(int))
    thrust = "F_t [N]" if wong_reece else "H [N]"
    header = (f"  {'slip':>7} {'DP [N]':>10} {'DP/W':>8} {thrust:>10} {'R [N]':>9} {'T [N m]':>9} "
              f"{'z [m]':>9} {'eta':>7}")
    for i, load in enumerate(result.normal_load):
        lines.append("")
        sp = result.self_propelled_slip[i]
        pe = result.peak_efficiency_slip[i]
        if wong_reece:   # sinkage and resistance change with slip: at s = 0
            j0 = int(np.argmin(np.abs(result.slip)))
            lines.append(f"load W = {_number(load)} N: at s = {result.slip[j0]:.3g} sinkage z = "
                         f"{_number(result.sinkage[i, j0], 4)} m, motion resistance R = "
                         f"{_number(result.motion_resistance[i, j0], 5)} N")
        else:
            lines.append(f"load W = {_number(load)} N: sinkage z = {_number(result.sinkage[i, 0], 4)} m, "
                         f"motion resistance R = {_number(result.motion_resistance[i, 0], 5)} N")
        if result.embedded is not None and result.embedded[i].any():
            at = result.slip[result.embedded[i]]
            where = "at every slip" if at.size == result.slip.size else f"at slips {at.min():.3g} to {at.max():.3g}"
            lines.append(f"  EMBEDDED {where}: the wheel is sunk to its axle (z >= D/2 = {_number(wheel.radius)} m); "
                         "the forces there are the clamped geometry's, not a rolling wheel's")
        lines.append("  self-propelled (DP = 0): " + (f"s = {sp:.5f}" if math.isfinite(sp) else
                                                     "never (DP < 0 up to s = 1: the wheel cannot propel itself)"))
        lines.append("  peak tractive efficiency: " + (f"{result.peak_efficiency[i]:.4f} at s = {pe:.5f}"
                                                      if math.isfinite(pe) else "none (DP never > 0)"))
        lines.append(header)
        for j in rows:
            lines.append(f"  {result.slip[j]:>7.3f} {result.drawbar_pull[i, j]:>10.4g} "
                         f"{result.drawbar_pull_coefficient[i, j]:>8.4f} {result.tractive_force[i, j]:>10.4g} "
                         f"{result.motion_resistance[i, j]:>9.4g} {result.driving_torque[i, j]:>9.4g} "
                         f"{result.sinkage[i, j]:>9.4g} {result.tractive_efficiency[i, j]:>7.4f}")
    return "\n".join(lines)


def run(args) -> int:
    """Handler of ``terramech rig``."""
    wheel_cli.refuse_empty_paths(args, "rig", ("csv", "plot"))
    for flag, path in (("--csv", args.csv), ("--plot", args.plot)):
        if path:
            _refuse_result_folder(flag, path)
    result = evaluate(args)
    if args.csv:
        _write(lambda: write_csv(result, args.csv), "--csv", args.csv)
    if args.plot:
        _plot(result, args)
    if args.json:
        print(json.dumps(as_json(result, args)))
    else:
        print(format_report(result, args))
        for flag, path in (("csv", args.csv), ("plot", args.plot)):
            if path:
                print(f"{flag}: {path}")
    sys.stdout.flush()
    return 0


def _refuse_result_folder(flag, path) -> None:
    """``--csv`` and ``--plot`` must not write into a results directory (a run's or a study's): it would
    replace its files."""
    from pathlib import Path

    from . import UsageError

    folder = Path(path).parent
    if (folder / "summary.json").is_file():
        raise UsageError(f"terramech rig: error: {flag} {str(path)!r}: {folder} is a terramech results directory "
                         "(it holds summary.json); a file written there would change or replace a result's file; "
                         "write the rig's table outside it")


def _write(action, flag, path):
    from . import UsageError

    try:
        action()
    except OSError as error:
        reason = error.strerror or str(error)
        raise UsageError(f"terramech rig: error: {flag} {path!r}: cannot write: {reason}") from None


def _plot(result, args) -> None:
    from .. import plotting
    from . import UsageError

    try:
        _write(lambda: result.plot(args.plot), "--plot", args.plot)
    except ImportError as error:
        if str(error) != plotting.MISSING_MATPLOTLIB:
            raise
        raise UsageError("terramech rig: error: --plot needs matplotlib, which is not installed; "
                         'pip install "terramech[plot]"') from None
    except ValueError as error:
        raise UsageError(f"terramech rig: error: --plot {error}") from None
