"""The numpy reference step for Wong-Reece rovers: the test oracle of the kernel's Wong-Reece path.

The same scheme as the compiled kernel (decision D22), written with the vectorised
model of :mod:`terramech.wong_reece`:

* at the step's start each wheel's entry angle is solved by
  :meth:`WongReeceResistance.evaluate` at the step's load and the slip the wheel starts
  the step with; the normal stress on the model's quadrature nodes is then frozen for
  the step (the nodes and stresses from the library's own rule: ``_nodes``,
  ``_braked_split``, ``_sigma``);
* the shear on that frozen field at a slip s is Janosi-Hanamoto's, summed over the
  nodes: the tractive force r_s b sum(tau cos theta) and the torque r_s^2 b sum(tau),
  with their slip derivatives d tau / ds = strength exp(-|j|) dj/ds;
* the implicit step is backward Euler by semi-smooth Newton on (V, omega), as
  :mod:`terramech.sim.dynamics`, with the soil's torque in the wheel equation (not r H:
  the shear acts at r_s and the normal stress has a moment of its own);
* the resistance is the normal stress's horizontal part with eq. (15)'s rolling
  friction, the same in both directions (no bulldozing term);
* a wheel moving backwards is the mirror of one moving forwards: slip -s, forces and
  torque negated.
"""

from __future__ import annotations

import math

import numpy as np

from .. import wong_reece as wr
from ..contact import WheelSoilContact
from ..wheel import WheelParameter
from .control import available_torque, available_torque_slope, control, stop_logic
from .dynamics import BatchModel, State, _chassis_slope, _row_sum, regularised_slip
from .torques import TorqueBalance
from .vehicle import normal_loads

__all__ = ["step_wong_reece", "FrozenField"]


class FrozenField:
    """The normal stress of every wheel of a batch at its step-start state, on the model's nodes.

    Arrays (N, nodes) for N wheels (flattened (B, W)): the nodes' angles, sin and cos,
    sigma dtheta and (c + sigma tan phi) dtheta, and per wheel theta_1, r, r_s, K, b.
    """

    def __init__(self, models, load, slip):
        n = len(models)
        self.theta1 = np.zeros(n)
        self.sinkage = np.zeros(n)
        self.resistance = np.zeros(n)
        self.length = np.zeros(n)
        nodes = 3 * wr.QUADRATURE_NODES
        self.theta = np.zeros((n, nodes))
        self.strength_w = np.zeros((n, nodes))
        self.r, self.r_s, self.K, self.b = (np.zeros(n) for _ in range(4))
        for i, model in enumerate(models):
            forces = model.evaluate(np.array([load[i]]), slip=np.array([slip[i]]))
            soil, wheel = model.contact.soil, model.contact.wheel
            self.theta1[i] = forces.entry_angle[0]
            self.sinkage[i] = forces.sinkage[0]
            self.resistance[i] = forces.total_resistance[0]
            self.length[i] = forces.contact_length[0]
            self.r[i], self.r_s[i], self.K[i], self.b[i] = (wheel.radius, model.shear_radius, soil.shear_modulus,
                                                            wheel.width)
            if not load[i] > 0.0:
                continue      # no contact: no nodes, no shear
            theta, strength_w = _nodes_of(model, self.theta1[i], slip[i])
            self.theta[i, :theta.size] = theta
            self.strength_w[i, :theta.size] = strength_w
        self.sin = np.sin(self.theta)
        self.cos = np.cos(self.theta)

    def shear(self, slip):
        """(tractive force, its slip derivative, torque, its slip derivative) at slips ``slip`` (N,)."""
        rho = np.where(slip >= 0.0, 1.0 - slip, 1.0 / np.maximum(1.0 + slip, wr._SKID_FLOOR))
        q = np.maximum(1.0 + slip, wr._SKID_FLOOR)
        drho = np.where(slip >= 0.0, -1.0, -1.0 / (q * q))
        t1 = self.theta1[:, None]
        gap = np.sin(t1) - self.sin
        j = (t1 - self.theta) * (self.r_s / self.K)[:, None] - (self.r / self.K * rho)[:, None] * gap
        decay = np.exp(-np.abs(j))
        tau = np.sign(j) * (1.0 - decay) * self.strength_w
        dtau = self.strength_w * decay * (-(self.r / self.K * drho)[:, None] * gap)
        sb = self.r_s * self.b
        return (sb * (tau * self.cos).sum(axis=1), sb * (dtau * self.cos).sum(axis=1),
                self.r_s * sb * tau.sum(axis=1), self.r_s * sb * dtau.sum(axis=1))


def _nodes_of(model: wr.WongReeceResistance, theta1: float, slip: float):
    """The rule's nodes at one state (two panels split at theta_m; a third at a braked wheel's feature).

    As ``wong_reece._two_panels`` / ``_three_panels``: the library's node rule, split and
    stress law, for one wheel; returns the nodes' angles and (c + sigma tan phi) dtheta.
    """
    soil, wheel = model.contact.soil, model.contact.wheel
    s = np.array([slip])
    n, rho, multiplier = model._parameters(s)
    const = wr._Constants(k=soil.k_c / wheel.width + soil.k_phi, c=soil.cohesion,
                          tan_phi=math.tan(soil.friction_angle), K=soil.shear_modulus, r=wheel.radius,
                          r_s=model.shear_radius, b=wheel.width, theta2=model.rear_angle)
    u, du = wr._nodes(wr.QUADRATURE_NODES)
    theta2 = max(const.theta2, -theta1)
    theta_m = (model.a0 + model.a1 * slip) * theta1
    split = wr._braked_split(np.array([theta1]), rho, const, np.array([theta2]))[0] if rho[0] > 1.0 else math.nan
    if math.isnan(split):
        # front panel from theta_1 down, rear panel from theta_2 up; the rear node's stress is its front node's
        span_f, span_r = theta1 - theta_m, theta_m - theta2
        front = theta1 - span_f * u
        theta = np.concatenate((front, theta2 + span_r * u))
        cos_e = np.concatenate((np.cos(front), np.cos(front)))
        weight = np.concatenate((span_f * du, span_r * du))
    else:
        # three panels split at theta_m and the braked feature; behind theta_m the stress is the front's at the
        # angle mapped from [theta_2, theta_m] onto [theta_1, theta_m]
        e1, e2 = min(theta_m, split), max(theta_m, split)
        bounds = ((theta2, e1), (e1, e2), (e2, theta1))
        theta = np.concatenate([upper - (upper - lower) * u for lower, upper in bounds])
        weight = np.concatenate([(upper - lower) * du for lower, upper in bounds])
        scale = (theta1 - theta_m) / max(theta_m - theta2, 1e-300)
        rear = np.cos(theta1 - (theta - theta2) * scale)
        nq = u.size
        middle_in_front = split >= theta_m
        cos_e = np.concatenate((rear[:nq], np.cos(theta[nq:2 * nq]) if middle_in_front else rear[nq:2 * nq],
                                np.cos(theta[2 * nq:])))
    sigma = wr._sigma(cos_e[None, :], np.array([[theta1]]), n, multiplier, const)[0]
    return theta, (const.c + sigma * const.tan_phi) * weight


def _wheel_models(model: BatchModel, load_shape, x):
    """A WongReeceResistance for every wheel of every rover, on the soil under it: a list in (B, W) order."""
    terrain = model.terrain
    zone = terrain.zone_at(x[:, None] + model.wheel_offset)
    out = []
    b, w = load_shape
    for i in range(b):
        options = model.wheel_models[i]
        for j in range(w):
            wheel = WheelParameter(diameter=float(model.wheel.diameter[i, j]), width=float(model.wheel.width[i, j]),
                                   grouser_count=int(model.wheel.grouser_count[i, j]),
                                   grouser_height=float(model.wheel.grouser_height[i, j]))
            contact = WheelSoilContact(terrain.zones[int(zone[i, j])].soil, wheel)
            out.append(wr.WongReeceResistance(contact, a0=options.a0, a1=options.a1, rear_angle=options.rear_angle,
                                              sinkage_exponent_slope=options.sinkage_exponent_slope,
                                              lyasko=options.lyasko, grouser_factor=options.grouser_factor))
    return out


def step_wong_reece(model: BatchModel, state: State, dt: float):
    """Advance every (Wong-Reece) rover of ``model`` by ``dt`` [s]; returns (new state, channels of this step)."""
    wheel = model.wheel
    x, v, omega = state.position, state.speed, state.angular_speed
    radius = model.radius
    floor = model.slip_speed_floor
    slope = model.terrain.slope_at(x)
    pitch = _chassis_slope(model, x)
    stopping, stop_index, stop_timer = stop_logic(model.profile, x, v, state.stop_index, state.stop_timer,
                                                  model.hold_speed, dt)
    target = np.where(stopping, 0.0, model.profile.at(x))
    available = available_torque(model.stall_torque, omega, model.max_wheel_speed, rated_power=model.rated_power)
    demand, brake, integral_rate = control(v, target, state.integral, model.kp, model.ki, model.hold_speed,
                                           model.stall_torque, available, model.brake_torque)
    load = normal_loads(model.weight, pitch, state.longitudinal_force, model.axle_offset, model.axle_stiffness,
                        model.com_height, model.wheels_per_axle)
    coefficient = wheel.rolling_coefficient + (wheel.braked_rolling_coefficient - wheel.rolling_coefficient) * (
        brake / np.where(model.brake_torque > 0.0, model.brake_torque, 1.0))
    # --- the step's frozen stress field, at the slip each wheel starts the step with (mirrored backwards)
    mirror = np.where(v < 0.0, -1.0, 1.0)[:, None] * np.ones_like(load)
    s0 = mirror * regularised_slip(v[:, None], omega * radius, floor, partials=False)
    shape = load.shape
    field = FrozenField(_wheel_models(model, shape, x), load.ravel(), s0.ravel())

    def law(s):
        """(thrust, dthrust/ds, soil torque, dtorque/ds) at slips s (B, W), mirrored."""
        ft, dft, tq, dtq = field.shear((mirror * s).ravel())
        return (mirror * ft.reshape(shape), dft.reshape(shape), mirror * tq.reshape(shape), dtq.reshape(shape))

    loaded = load.ravel() > 0.0
    most = np.where(loaded, field.shear(np.ones(load.size))[2], 0.0).reshape(shape)
    sinkage = field.sinkage.reshape(shape)
    compression = field.resistance.reshape(shape)
    rolling = np.maximum(load, 0.0) * coefficient
    resistance = compression + rolling
    soil = model.soil_under(x[:, None] + model.wheel_offset)
    bearing = soil.cohesion * soil.N_c + soil.unit_weight * (sinkage * soil.N_q + 0.5 * wheel.width * soil.N_gamma)
    safe = field.length.reshape(shape) * wheel.width * bearing
    gravity_force = model.weight * np.sin(slope)
    v_new, omega_new, iterations, capped, _pushed = _implicit_step(
        model, v, omega, demand, brake, law, _row_sum(resistance), gravity_force, dt)
    line = available_torque(model.stall_torque, omega_new, model.max_wheel_speed, rated_power=model.rated_power)
    motor = np.minimum(demand, line)
    s = regularised_slip(v_new[:, None], omega_new * radius, floor, partials=False)
    thrust, _d, soil_torque, _dt = law(s)
    max_thrust = most / radius
    torques = TorqueBalance.collect(radius, motor, demand, max_thrust, resistance, load, model.weight, slope, brake)
    longitudinal = model.mass * (v_new - v) / dt + gravity_force
    new_state = State(time=state.time + dt, position=x + dt * v_new * np.cos(slope), speed=v_new,
                      angular_speed=omega_new, integral=state.integral + dt * integral_rate,
                      longitudinal_force=longitudinal, stop_index=stop_index, stop_timer=stop_timer)
    speed = np.abs(v_new)[:, None]
    channels = {
        "slope": slope, "target_speed": target, "pitch": pitch,
        "normal_load": load, "sinkage": sinkage, "entry_angle": field.theta1.reshape(shape), "slip": s,
        "tractive_force": thrust, "soil_torque": soil_torque, "max_tractive_force": max_thrust,
        "resistance": resistance, "compression": compression, "bulldozing": np.zeros(shape), "rolling": rolling,
        "motor_torque": motor, "brake_torque": brake, "safe_load": safe, "overloaded": load > safe,
        "regime": torques.regime(v_new > model.moving_speed, _row_sum(thrust) > _row_sum(resistance) + gravity_force),
        "motor_limited": (demand > line) & (model.stall_torque > 0.0), "iterations": iterations, "capped": capped,
        "motor_power": motor * omega_new, "battery_power": np.maximum(motor * omega_new, 0.0) / model.efficiency,
        "slip_power": soil_torque * omega_new - thrust * v_new[:, None],
        "compaction_power": compression * speed, "bulldozing_power": np.zeros(shape), "rolling_power": rolling * speed,
        "brake_power": brake * np.abs(omega_new),
    }
    return new_state, channels


def _implicit_step(model, v, omega, demand, brake, law, resistance, gravity_force, dt):
    """Backward Euler for (V, omega) by semi-smooth Newton, as ``dynamics._implicit_step`` with the law's torque.

    The wheel's equation carries the soil's torque T(s) and its slope, not r H(s).
    Returns (V+, omega+, iterations, capped, pushed).
    """
    radius, inertia, m = model.radius, model.inertia, model.mass
    stall, top, power = model.stall_torque, model.max_wheel_speed, model.rated_power
    hold = dt * brake
    v_new, omega_new = v.copy(), omega.copy()
    s_previous = None
    done = np.zeros(v.shape, dtype=bool)
    iterations = np.zeros(v.shape, dtype=np.int64)
    pushed = np.zeros(v.shape)
    for _ in range(model.newton_max_iterations):
        iterations += ~done
        s, ds_du, ds_dv = regularised_slip(v_new[:, None], omega_new * radius, model.slip_speed_floor)
        if s_previous is not None:
            crossed = s * s_previous < 0.0        # a step across s = 0 restarts there (see dynamics)
            if crossed.any():
                omega_new = np.where(crossed, v_new[:, None] / radius, omega_new)
                s, ds_du, ds_dv = regularised_slip(v_new[:, None], omega_new * radius, model.slip_speed_floor)
        s_previous = s
        thrust, slope_h, torque_soil, slope_t = law(s)
        a, c = slope_h * ds_du * radius, -slope_h * ds_dv
        at, ct = slope_t * ds_du * radius, -slope_t * ds_dv
        line = available_torque(stall, omega_new, top, rated_power=power)
        g = np.where(line < demand, available_torque_slope(stall, omega_new, top, rated_power=power), 0.0)
        torque = np.minimum(demand, line)
        diag = inertia + dt * at - dt * g
        q0 = inertia * omega + dt * (torque - g * omega_new) - dt * (torque_soil - at * omega_new
                                                                    + ct * v_new[:, None])
        q_now = q0 + dt * ct * v_new[:, None]
        free = np.abs(q_now) > hold
        beta = np.where(free, dt * ct / diag, 0.0)
        alpha = np.where(free, (q0 - hold * np.sign(q_now)) / diag, 0.0)
        lhs = m + dt * _row_sum(c - a * beta)
        rhs = m * v + dt * (_row_sum(thrust - a * omega_new + c * v_new[:, None] + a * alpha) - gravity_force)
        ahead, behind = rhs - dt * resistance, -rhs - dt * resistance
        v_next = np.where(ahead > 0.0, ahead / lhs, np.where(behind > 0.0, -behind / lhs, 0.0))
        q = q0 + dt * ct * v_next[:, None]
        omega_next = np.sign(q) * np.maximum(np.abs(q) - hold, 0.0) / diag
        change = np.maximum(np.abs(v_next - v_new), (np.abs(omega_next - omega_new) * radius).max(axis=1))
        pushed = np.where(done, pushed, rhs)
        v_new = np.where(done, v_new, v_next)
        omega_new = np.where(done[:, None], omega_new, omega_next)
        done |= change <= model.newton_tolerance
        if done.all():
            break
    return v_new, omega_new, iterations, ~done, pushed

