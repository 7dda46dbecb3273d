"""The numpy reference step: many rovers advance together, one implicit step at a time.

This is the test oracle of the compiled kernel (:mod:`terramech.kernel`), which
runs every simulation: the same scheme, written with the vectorised formulas of
:mod:`terramech.formulas`.  State per rover b: horizontal position x[b], speed along
the ground V[b], PI integrator I[b]; per wheel w: angular speed omega[b, w].

Integration scheme
------------------
Backward (implicit) Euler on the chassis speed and every wheel's angular speed,

    m (V+ - V) / dt       = sum_w H_w(V+, omega_w+) - R(V+) - m g sin(theta)
    I_w (omega_w+ - omega_w) / dt = T_w - r H_w(V+, omega_w+) - T_b,w Sgn(omega_w+)

solved by semi-smooth Newton until no speed (V, or a rim's omega r) moves by more
than ``newton_tolerance`` between iterations, at most ``newton_max_iterations`` times
(a step that hits the cap is counted).  H is the paper's tractive force at the slip
of (V+, omega+); the motion resistance R and the brake torque T_b enter as Coulomb
(set-valued) terms, so a resistance never pushes a rover at rest and a brake holds a
wheel exactly still.  R has a value for each direction, since the leading axle
bulldozes (decision D13): the front one if the step moves the rover forward, the rear
one if backward; at rest, the direction it is pushed.  The linearised system is
solved in closed form with a projection for each Coulomb term (an "arrow" system,
every wheel coupled to the chassis only).  Backward Euler is unconditionally stable
on this monotone system, so the stiff thrust–slip curve near zero slip neither blows
up nor chatters.  Newton's Jacobian needs only the slope of eq. (23)'s bracket,
which is evaluated here (machinery, not physics: a wrong slope would only slow
convergence, the residual is the library's force).

Below ``slip_speed_floor`` the slip denominator max(|omega r|, |V|) is held at the
floor, which makes the slip well defined at rest (decision D3 gives 0/0 there) and
keeps the Jacobian finite; above it slip is exactly :func:`terramech.slip_ratio`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from .. import formulas as f
from ..formulas._xp import vector
from ..resistance import evaluate_forces
from .control import SpeedProfile, available_torque, available_torque_slope, control, stop_logic
from .terrain import Terrain
from .torques import TorqueBalance
from .vehicle import normal_loads

__all__ = ["BatchModel", "State", "step", "regularised_slip"]


def regularised_slip(speed, circumferential_speed, floor, partials=True):
    """Slip (omega r - V) / max(|omega r|, |V|, floor), clipped to [-1, 1], and its partials.

    Returns s, ds/du, ds/dV with u = omega r (s alone with ``partials=False``).  With D
    the denominator: where D = |u|, ds/du = (1 - s sign(u)) / D and ds/dV = -1 / D;
    where D = |V|, ds/du = 1 / D and ds/dV = (-1 - s sign(V)) / D; at the floor 1 / D
    and -1 / D; 0 where clipped.
    """
    u, v = circumferential_speed, speed
    au, av = np.abs(u), np.abs(v)
    scale = np.maximum(np.maximum(au, av), floor)
    s_raw = (u - v) / scale
    s = np.clip(s_raw, -1.0, 1.0)
    if not partials:
        return s
    inside = (s == s_raw) / scale                                  # 1 / D, or 0 where clipped
    ds_du = inside * (1.0 - np.where((au >= av) & (au >= floor), s * np.sign(u), 0.0))
    ds_dv = inside * (-1.0 - np.where((av > au) & (av >= floor), s * np.sign(v), 0.0))
    return s, ds_du, ds_dv


def _shear_factor_slope(x):
    """d/dx of 1 - (1 - exp(-x)) / x, the bracket of eq. (23) as a function of x = |s| l / K.

    (1 - (1 + x) exp(-x)) / x**2, summed as its series 1/2 - x/3 + x**2/8 - x**3/30 below
    x = 0.05, where the closed form cancels.
    """
    return vector.piecewise(x, x >= 0.05, lambda t: (-np.expm1(-t) - t * np.exp(-t)) / (t * t),
                            lambda t: 0.5 - t * (1.0 / 3.0 - t * (1.0 / 8.0 - t / 30.0)))


@dataclass
class BatchModel:
    """Every parameter of a batch of rovers as arrays: (B,) per rover, (B, W) per wheel."""

    terrain: Terrain
    profile: SpeedProfile
    mass: np.ndarray
    gravity: np.ndarray
    com_height: np.ndarray
    axle_offset: np.ndarray          # (B, A), from the centre of mass
    axle_stiffness: np.ndarray       # (B, A)
    wheels_per_axle: np.ndarray      # (A,)
    wheel_axle: np.ndarray           # (W,)
    wheel: SimpleNamespace           # WheelParameter fields as (B, W) arrays
    inertia: np.ndarray              # (B, W)
    stall_torque: np.ndarray         # (B, W) at the wheel
    max_wheel_speed: np.ndarray      # (B, W)
    efficiency: np.ndarray           # (B, W)
    brake_torque: np.ndarray         # (B, W)
    kp: np.ndarray
    ki: np.ndarray
    hold_speed: np.ndarray
    rated_power: np.ndarray | None = None   # (B, W) [W], inf for no power limit (None: inf everywhere)
    slip_speed_floor: float = 0.01
    moving_speed: float = 0.01
    newton_tolerance: float = 1e-9
    newton_max_iterations: int = 30
    names: list = field(default_factory=list)
    wheel_names: list = field(default_factory=list)
    wheel_models: list = field(default_factory=list)   # per rover; empty: the white paper's model for all

    @property
    def batch(self) -> int:
        return self.mass.shape[0]

    def __post_init__(self):
        if self.rated_power is None:
            self.rated_power = np.full(self.stall_torque.shape, np.inf)
        self.weight = self.mass * self.gravity                       # (B,) [N]
        self.radius = 0.5 * self.wheel.diameter                      # (B, W) [m]
        self.wheel_offset = self.axle_offset[:, self.wheel_axle]     # (B, W) from the centre of mass [m]
        self.single_soil = len(self.terrain.zones) == 1
        self._soil = SimpleNamespace(**self.terrain.soil_at(0.0)) if self.single_soil else None

    def soil_under(self, wheel_x):
        """The soil under every wheel (floats when the terrain has one zone)."""
        return self._soil if self.single_soil else SimpleNamespace(**self.terrain.soil_at(wheel_x))

    @classmethod
    def from_rovers(cls, rovers, controllers, terrain: Terrain, profile: SpeedProfile, *,
                    slip_speed_floor=0.01, moving_speed=0.01, newton_tolerance=1e-9, newton_max_iterations=30,
                    names=None, wheel_models=None) -> BatchModel:
        """Stack rovers (same axle layout) and their controllers into one batch."""
        rovers, controllers = list(rovers), list(controllers)
        layout = [(a.wheels,) for a in rovers[0].axles]
        for rover in rovers:
            if [(a.wheels,) for a in rover.axles] != layout:
                raise ValueError("every rover of a batch needs the same axles and wheels per axle")
        per_axle = np.array([a.wheels for a in rovers[0].axles])
        wheel_axle = np.repeat(np.arange(per_axle.size), per_axle)

        def axle_values(getter):
            return np.array([[getter(a) for a in r.axles] for r in rovers], dtype=float)[:, wheel_axle]

        wheel = SimpleNamespace(
            diameter=axle_values(lambda a: a.wheel.diameter),
            width=axle_values(lambda a: a.wheel.width),
            rolling_coefficient=axle_values(lambda a: a.wheel.rolling_coefficient),
            braked_rolling_coefficient=axle_values(lambda a: a.wheel.braked_rolling_coefficient),
            grouser_count=axle_values(lambda a: a.wheel.grouser_count),
            grouser_height=axle_values(lambda a: a.wheel.grouser_height),
        )
        wheel.has_grousers = bool(np.any(wheel.grouser_height > 0.0))
        return cls(
            terrain=terrain, profile=profile,
            mass=np.array([r.mass for r in rovers], dtype=float),
            gravity=np.array([r.gravity for r in rovers], dtype=float),
            com_height=np.array([r.com_height for r in rovers], dtype=float),
            axle_offset=np.array([[a.position - r.com_position for a in r.axles] for r in rovers], dtype=float),
            axle_stiffness=np.array([[a.suspension_stiffness for a in r.axles] for r in rovers], dtype=float),
            wheels_per_axle=per_axle, wheel_axle=wheel_axle, wheel=wheel,
            inertia=axle_values(lambda a: a.inertia),
            stall_torque=axle_values(lambda a: a.drive.wheel_torque if a.drive else 0.0),
            max_wheel_speed=axle_values(lambda a: a.drive.max_wheel_speed if a.drive else 1.0),
            rated_power=axle_values(lambda a: a.drive.power_limit if a.drive else np.inf),
            efficiency=axle_values(lambda a: a.drive.efficiency if a.drive else 1.0),
            brake_torque=axle_values(lambda a: a.brake_torque),
            kp=np.array([c.kp for c in controllers], dtype=float),
            ki=np.array([c.ki for c in controllers], dtype=float),
            hold_speed=np.array([c.hold_speed for c in controllers], dtype=float),
            slip_speed_floor=float(slip_speed_floor), moving_speed=float(moving_speed),
            newton_tolerance=float(newton_tolerance), newton_max_iterations=int(newton_max_iterations),
            names=list(names or [r.name for r in rovers]), wheel_names=rovers[0].wheel_names(),
            wheel_models=list(wheel_models or []),
        )


@dataclass
class State:
    """The state of a batch: (B,) per rover, (B, W) per wheel."""

    time: float
    position: np.ndarray
    speed: np.ndarray
    angular_speed: np.ndarray
    integral: np.ndarray
    longitudinal_force: np.ndarray   # sum of ground forces at the last step (load transfer) [N]
    stop_index: np.ndarray           # next stop of the speed profile
    stop_timer: np.ndarray           # time held at that stop [s]

    @classmethod
    def at_rest(cls, model: BatchModel, position=0.0) -> State:
        b, w = model.wheel.diameter.shape
        return cls(time=0.0, position=np.full(b, float(position)), speed=np.zeros(b),
                   angular_speed=np.zeros((b, w)), integral=np.zeros(b), longitudinal_force=np.zeros(b),
                   stop_index=np.zeros(b, dtype=np.int64), stop_timer=np.zeros(b))


def _row_sum(x):
    """Sum over the wheels in index order (the compiled kernel's order), so both paths round alike."""
    total = x[:, 0].copy()
    for w in range(1, x.shape[1]):
        total += x[:, w]
    return total


def _chassis_slope(model: BatchModel, x):
    offsets = model.axle_offset
    front = x + offsets[:, -1]
    rear = x + offsets[:, 0]
    terrain = model.terrain
    return np.arctan((terrain.ground_at(front) - terrain.ground_at(rear)) / (front - rear))


def _implicit_step(model, v, omega, demand, brake, ideal, length, shear_modulus, resistance_forward,
                   resistance_backward, gravity_force, dt):
    """Backward Euler for (V, omega) by semi-smooth Newton; returns (V+, omega+).

    Linearised about the iterate, H+ = H + a (omega+ - omega_k) - c (V+ - V_k) with
    a = dH/d(omega) >= 0 and c = -dH/dV >= 0, and the motor torque
    min(demand, available(omega+)) = T_k + g (omega+ - omega_k) with g = dT/d(omega) <= 0
    the slope of the branch of the drive's limit that is active, the sloped part of the
    torque–speed line or the rated power's P / omega (implicit too: explicit, the line is
    unstable for dt > 2 I omega_max / T_stall).  Each wheel's equation then gives
    omega+ as a projection (the brake's Coulomb term) that is affine in V+; put into
    the chassis equation, V+ is one more projection (the resistances' Coulomb term).
    """
    radius, inertia, m = model.radius, model.inertia, model.mass
    stall, top, power = model.stall_torque, model.max_wheel_speed, model.rated_power
    hold = dt * brake
    v_new, omega_new = v.copy(), omega.copy()
    s_previous = None
    done = np.zeros(v.shape, dtype=bool)
    iterations = np.zeros(v.shape, dtype=np.int64)
    pushed = np.zeros(v.shape)      # the last momentum balance before the resistances: its sign at rest
    for _ in range(model.newton_max_iterations):
        iterations += ~done
        s, ds_du, ds_dv = regularised_slip(v_new[:, None], omega_new * radius, model.slip_speed_floor)
        if s_previous is not None:
            # Thrust is odd in slip: concave for s > 0, convex for s < 0.  A Newton step that
            # jumps across s = 0 can cycle between the two sides; restarted at s = 0 (where the
            # tangent lies on the safe side of both branches) it converges monotonically.
            crossed = s * s_previous < 0.0
            if crossed.any():
                omega_new = np.where(crossed, v_new[:, None] / radius, omega_new)
                s, ds_du, ds_dv = regularised_slip(v_new[:, None], omega_new * radius, model.slip_speed_floor)
        s_previous = s
        thrust = ideal * f.shear_displacement_factor(s, length, shear_modulus)     # eq. (23) / (26)
        slope_h = ideal * _shear_factor_slope(np.abs(s) * length / shear_modulus) * (length / shear_modulus)
        a = slope_h * ds_du * radius
        c = -slope_h * ds_dv
        line = available_torque(stall, omega_new, top, rated_power=power)
        g = np.where(line < demand, available_torque_slope(stall, omega_new, top, rated_power=power), 0.0)
        torque = np.minimum(demand, line)
        diag = inertia + dt * radius * a - dt * g
        q0 = inertia * omega + dt * (torque - g * omega_new) - dt * radius * (thrust - a * omega_new
                                                                             + c * v_new[:, None])
        q_now = q0 + dt * radius * c * v_new[:, None]
        free = np.abs(q_now) > hold                               # brake not holding the wheel
        beta = np.where(free, dt * radius * c / diag, 0.0)         # omega+ = alpha + beta V+
        alpha = np.where(free, (q0 - hold * np.sign(q_now)) / diag, 0.0)
        lhs = m + dt * _row_sum(c - a * beta)
        rhs = m * v + dt * (_row_sum(thrust - a * omega_new + c * v_new[:, None] + a * alpha) - gravity_force)
        # the resistances' Coulomb term, with its own value for each direction (the leading axle bulldozes)
        ahead, behind = rhs - dt * resistance_forward, -rhs - dt * resistance_backward
        v_next = np.where(ahead > 0.0, ahead / lhs, np.where(behind > 0.0, -behind / lhs, 0.0))
        q = q0 + dt * radius * c * v_next[:, None]
        omega_next = np.sign(q) * np.maximum(np.abs(q) - hold, 0.0) / diag
        # converged: no speed (chassis, or a rim's omega r) moved by more than the tolerance
        change = np.maximum(np.abs(v_next - v_new), (np.abs(omega_next - omega_new) * radius).max(axis=1))
        pushed = np.where(done, pushed, rhs)
        v_new = np.where(done, v_new, v_next)
        omega_new = np.where(done[:, None], omega_new, omega_next)
        done |= change <= model.newton_tolerance
        if done.all():
            break
    return v_new, omega_new, iterations, ~done, pushed


def step(model: BatchModel, state: State, dt: float, active=None):
    """Advance every rover by ``dt`` [s]; returns (new state, channels of this step).

    ``active`` (B,) bool freezes the rovers whose run has ended.
    """
    terrain, wheel = model.terrain, model.wheel
    x, v, omega = state.position, state.speed, state.angular_speed
    radius = model.radius
    # --- observe: what each wheel stands on
    soil = model.soil_under(x[:, None] + model.wheel_offset)
    slope = terrain.slope_at(x)                      # under the centre of mass: gravity
    pitch = _chassis_slope(model, x)                 # axle to axle: load distribution
    # --- control
    stopping, stop_index, stop_timer = stop_logic(model.profile, x, v, state.stop_index, state.stop_timer,
                                                  model.hold_speed, dt)
    target = np.where(stopping, 0.0, model.profile.at(x))
    available = available_torque(model.stall_torque, omega, model.max_wheel_speed, rated_power=model.rated_power)
    demand, brake, integral_rate = control(
        v, target, state.integral, model.kp, model.ki, model.hold_speed, model.stall_torque, available,
        model.brake_torque)
    braked = brake > 0.0
    # --- loads and the soil's answer at this load (library: eqs. 7-27)
    load = normal_loads(model.weight, pitch, state.longitudinal_force, model.axle_offset, model.axle_stiffness,
                        model.com_height, model.wheels_per_axle)
    # the leading axle bulldozes (decision D13): the front one going forward, the rear one backward.  Which
    # way the step goes is decided in the implicit step, so both end axles' bulldozing is evaluated here
    front = model.wheel_axle == model.axle_offset.shape[1] - 1
    rear = model.wheel_axle == 0
    if model.wheel_models:   # a rover whose model has bulldozing off has no leading wheel that bulldozes
        bulldoze = np.array([m.bulldozing for m in model.wheel_models])[:, None]
        front, rear = front & bulldoze, rear & bulldoze
    # eq. (15)'s two coefficients, released and engaged, are the ends of the brake's range: a brake
    # applying a fraction of its torque adds that fraction of the difference (a coefficient that
    # jumped at the first newton-metre of braking made steady descents chatter, see docs)
    coefficient = wheel.rolling_coefficient + (wheel.braked_rolling_coefficient - wheel.rolling_coefficient) * (
        brake / np.where(model.brake_torque > 0.0, model.brake_torque, 1.0))
    forces = evaluate_forces(soil, SimpleNamespace(**{**vars(wheel), "rolling_coefficient": coefficient}), load,
                             1.0, np.broadcast_to(front | rear, load.shape), False, broadcast=False)
    bulldozing_if_leading = forces.bulldozing
    ahead = forces.compression + np.where(front, bulldozing_if_leading, 0.0) + forces.rolling
    behind = forces.compression + np.where(rear, bulldozing_if_leading, 0.0) + forces.rolling
    ideal, length, shear_modulus = forces.ideal_tractive_force, forces.contact_length, soil.shear_modulus
    gravity_force = model.weight * np.sin(slope)
    # --- integrate: implicit step (backward Euler, semi-smooth Newton; see module docstring)
    v_new, omega_new, iterations, capped, pushed = _implicit_step(
        model, v, omega, demand, brake, ideal, length, shear_modulus, _row_sum(ahead), _row_sum(behind),
        gravity_force, dt)
    # the direction the rover moves, or at rest the one it is pushed: which axle leads, which resistance acts
    forward = (v_new > 0.0) | ((v_new == 0.0) & (pushed >= 0.0))
    leading = np.where(forward[:, None], front, rear)
    resistance = np.where(forward[:, None], ahead, behind)
    bulldozing = np.where(leading, bulldozing_if_leading, 0.0)
    total_resistance = _row_sum(resistance)
    line = available_torque(model.stall_torque, omega_new, model.max_wheel_speed, rated_power=model.rated_power)
    motor = np.minimum(demand, line)
    motor_limited = (demand > line) & (model.stall_torque > 0.0)
    # final forces at the new state
    s = regularised_slip(v_new[:, None], omega_new * radius, model.slip_speed_floor, partials=False)
    thrust = ideal * f.shear_displacement_factor(s, length, shear_modulus)
    if active is not None:
        keep = ~active
        v_new = np.where(keep, v, v_new)
        omega_new = np.where(keep[:, None], omega, omega_new)
    x_new = x + dt * v_new * np.cos(slope)
    if active is not None:
        x_new = np.where(active, x_new, x)
    longitudinal = model.mass * (v_new - v) / dt + gravity_force
    torques = TorqueBalance.collect(radius, motor, demand, forces.max_tractive_force, resistance, load,
                                    model.weight, slope, brake)
    new_state = State(
        time=state.time + dt, position=x_new, speed=v_new, angular_speed=omega_new,
        integral=state.integral + dt * integral_rate * (active if active is not None else 1.0),
        longitudinal_force=longitudinal if active is None else np.where(active, longitudinal,
                                                                         state.longitudinal_force),
        stop_index=stop_index, stop_timer=stop_timer,
    )
    channels = {
        "slope": slope, "target_speed": target,
        "normal_load": load, "sinkage": forces.sinkage, "slip": s, "tractive_force": thrust,
        "max_tractive_force": forces.max_tractive_force, "resistance": resistance,
        "compression": forces.compression, "bulldozing": bulldozing, "rolling": forces.rolling,
        "motor_torque": motor, "motor_demand": demand, "brake_torque": brake, "braked": braked,
        "safe_load": forces.safe_load, "overloaded": forces.overloaded,
        "regime": torques.regime(v_new > model.moving_speed,
                                 _row_sum(thrust) > total_resistance + gravity_force),
        "torques": torques, "motor_limited": motor_limited, "iterations": iterations, "capped": capped,
        "pitch": pitch,
        # power terms for the energy bookkeeping, all at the end-of-step state [W]
        "motor_power": motor * omega_new,
        "battery_power": np.maximum(motor * omega_new, 0.0) / model.efficiency,
        "slip_power": thrust * (omega_new * radius - v_new[:, None]),
        "compaction_power": forces.compression * np.abs(v_new)[:, None],
        "bulldozing_power": bulldozing * np.abs(v_new)[:, None],
        "rolling_power": forces.rolling * np.abs(v_new)[:, None],
        "brake_power": brake * np.abs(omega_new),
    }
    return new_state, channels
