"""Gradeability: the steepest slope each built-in scenario's rover climbs, and a few variants.

For each case prints the maximum slope (degrees), what limits it (the soil's traction or
the motor), and the limits of each alone.  Run ``python examples/gradeability.py``.
"""

import terramech as tm
from terramech.config import builtin_scenarios

cases = [(name, name, []) for name in builtin_scenarios()]
cases += [
    ("heavier rover (1200 kg)", "apollo15-traverse", ['rover.mass="1200 kg"']),
    ("weak motor (0.7 N m)", "apollo15-traverse", ['rover.drive.motor_torque="0.7 N m"']),
    ("20 grousers, 2 cm", "apollo15-traverse", ["rover.wheel.grouser_count=20", 'rover.wheel.grouser_height="2 cm"']),
    ("Lunar Sourcebook soil", "apollo15-traverse", ['terrain.soil.0.preset="lunar-sourcebook"']),
]


def degrees(value):
    return "none" if value is None else f"{value:.2f}"


print(f"{'case':<26} {'max slope [deg]':>15} {'limited by':>10} {'soil only':>9} {'motor only':>10}")
for label, scenario, overrides in cases:
    g = tm.gradeability(scenario, overrides)
    print(f"{label:<26} {g.max_slope_deg:>15.2f} {g.limited_by:>10} {degrees(g['traction_limit_slope_deg']):>9} "
          f"{degrees(g['motor_limit_slope_deg']):>10}")
