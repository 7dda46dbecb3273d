"""MJCF vehicles for the MuJoCo host's tests, written by hand (not by terramech)."""

from __future__ import annotations

import math

LRV_WHEELS = ("wheel_fl", "wheel_fr", "wheel_rl", "wheel_rr")
#: an LRV-class rover: 700 kg, four 0.818 m x 0.23 m wheels, wheelbase 2.29 m, track 1.83 m
LRV_MASS, WHEEL_MASS = 700.0, 10.0
HALF_BASE, HALF_TRACK = 1.145, 0.915
LUNAR_G = 1.62


def lrv_xml(ground='<geom name="ground" type="plane" size="60 60 0.1"/>', *, dt=0.002, actuator="velocity",
            kv=400.0, torque=150.0, z=0.45, extra_world="", slope=0.0, side_slope=0.0):
    """The rover on ``ground``; ``actuator`` "velocity" (a wheel-speed servo, ctrl in rad/s), "position" (wheels held)
    or "motor" (ctrl in N m).  ``slope`` (uphill along +x) and ``side_slope`` (rising towards +y) [deg] set the
    rover on a plane through the origin tilted as :func:`slope_plane` tilts it, its wheels 10 mm above it."""
    wheels = ""
    for name, x, y in (("fl", HALF_BASE, HALF_TRACK), ("fr", HALF_BASE, -HALF_TRACK),
                       ("rl", -HALF_BASE, HALF_TRACK), ("rr", -HALF_BASE, -HALF_TRACK)):
        wheels += f'''
      <body name="wheel_{name}" pos="{x} {y} 0">
        <joint name="axle_{name}" type="hinge" axis="0 1 0"/>
        <geom type="cylinder" size="0.409 0.115" euler="90 0 0" mass="{WHEEL_MASS}"/>
      </body>'''
    if actuator == "velocity":
        acts = "".join(f'<velocity joint="axle_{n}" kv="{kv}" forcerange="-{torque} {torque}"/>'
                       for n in ("fl", "fr", "rl", "rr"))
    elif actuator == "position":        # a parking brake: the wheel held at its angle
        acts = "".join(f'<position joint="axle_{n}" kp="{kv * 100}" kv="{kv}"/>' for n in ("fl", "fr", "rl", "rr"))
    else:
        acts = "".join(f'<motor joint="axle_{n}" gear="1" ctrlrange="-{torque} {torque}"/>'
                       for n in ("fl", "fr", "rl", "rr"))
    return f'''<mujoco><option timestep="{dt}" gravity="0 0 -{LUNAR_G}"/>
    <worldbody>{ground}{extra_world}
    <body name="chassis" pos="0 0 {z if not (slope or side_slope) else _height(slope, side_slope)}"
          euler="{side_slope} {-slope} 0"><freejoint/>
      <geom name="chassis" type="box" size="1.5 0.7 0.1" mass="{LRV_MASS - 4 * WHEEL_MASS}" pos="0 0 0.3"/>{wheels}
    </body></worldbody><actuator>{acts}</actuator></mujoco>'''


ROCKER_BOGIE_WHEELS = tuple(f"wheel_{side}{k}" for side in "lr" for k in (1, 2, 3))


def rocker_bogie_xml(ground='<geom name="ground" type="plane" size="60 60 0.1"/>', *, dt=0.002):
    """A six-wheel rocker-bogie rover (Earth gravity, 60 kg), each side a rocker with a bogie, wheel motors."""
    sides = ""
    for side, y in (("l", 0.45), ("r", -0.45)):
        sides += f'''
      <body name="rocker_{side}" pos="0 {y} -0.05">
        <joint name="rocker_{side}" type="hinge" axis="0 1 0" range="-30 30" damping="20"/>
        <geom type="capsule" fromto="0 0 0 0.35 0 -0.2" size="0.02" mass="2"/>
        <body name="wheel_{side}1" pos="0.35 0 -0.2">
          <joint name="axle_{side}1" type="hinge" axis="0 1 0"/>
          <geom type="cylinder" size="0.1 0.05" euler="90 0 0" mass="1"/>
        </body>
        <body name="bogie_{side}" pos="-0.2 0 -0.1">
          <joint name="bogie_{side}" type="hinge" axis="0 1 0" range="-30 30" damping="10"/>
          <geom type="capsule" fromto="0.2 0 -0.1 -0.2 0 -0.1" size="0.02" mass="1"/>
          <body name="wheel_{side}2" pos="0.2 0 -0.1">
            <joint name="axle_{side}2" type="hinge" axis="0 1 0"/>
            <geom type="cylinder" size="0.1 0.05" euler="90 0 0" mass="1"/>
          </body>
          <body name="wheel_{side}3" pos="-0.2 0 -0.1">
            <joint name="axle_{side}3" type="hinge" axis="0 1 0"/>
            <geom type="cylinder" size="0.1 0.05" euler="90 0 0" mass="1"/>
          </body>
        </body>
      </body>'''
    acts = "".join(f'<velocity joint="axle_{w[6:]}" kv="20" forcerange="-15 15"/>' for w in ROCKER_BOGIE_WHEELS)
    return f'''<mujoco><option timestep="{dt}" gravity="0 0 -9.81"/>
    <worldbody>{ground}
    <body name="body" pos="0 0 0.45"><freejoint/>
      <geom type="box" size="0.35 0.3 0.08" mass="48"/>{sides}
    </body></worldbody><actuator>{acts}</actuator></mujoco>'''


def _height(slope, side_slope):
    """Chassis height over the origin that puts the wheel centres r + 10 mm above the tilted plane, along its normal."""
    tilt = math.acos(math.cos(math.radians(slope)) * math.cos(math.radians(side_slope)))
    return (0.409 + 0.01) / math.cos(tilt)


def slope_plane(degrees, axis="y"):
    """A plane through the origin rising towards +x (axis "y") or towards +y (axis "x") by ``degrees``."""
    euler = f"0 {-degrees} 0" if axis == "y" else f"{degrees} 0 0"
    return f'<geom name="ground" type="plane" size="80 80 0.1" euler="{euler}"/>'
