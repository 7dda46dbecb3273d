"""The compiled simulation core: the whole time loop of one rover, on floats, with numba.

Every rover of a batch runs its own loop (``prange`` over rovers): observe, stops,
control, normal loads (with lift-off), the wheel model (white paper eqs. 7-27), the
implicit step, the torques and regimes, energy bookkeeping, events and the recorded
row.  Rovers share nothing, so a rover's result does not depend on the others in the
batch nor on the number of threads.

The wheel model here is a scalar transcription of :mod:`terramech.formulas`, in the
same operation order; the numpy step of :mod:`terramech.sim.dynamics` is the
reference it is tested against, one step at a time, to 1e-12.

Compiled with numpy's error model: a division by zero gives inf or nan instead of
raising inside the kernel (and costs no check at every division); the status check
after every step turns any non-finite state into an error.

Parameters travel as packed float arrays (see :mod:`terramech.sim.batch`, which
builds them); the column indices below name their fields.  A failure inside the
kernel (a state that became non-finite) is a status code in the rover's state that
Python turns into :class:`terramech.SimulationError`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

# torques.REGIME_TOLERANCE as a literal (held equal by a test): a constant imported from another module would be
# frozen into the cached kernel without invalidating it when it changes
REGIME_TOLERANCE = 1e-3

__all__ = ["run_chunk", "run_serial", "step_once", "wheel_forces", "shear_factor", "bracket_and_slope",
           "regularised_slip", "axle_loads", "wr_wheel", "wr_shear", "STATUS_QUANTITY"]

# --- per-rover parameters RP[b, :]
MASS, GRAVITY, COM_HEIGHT, KP, KI, HOLD, FLOOR, MOVING, DT, NSTEPS, STUCK_TIME, STUCK_SPEED, TOL, CAP, \
    NAXLES, NWHEELS, NPOINTS, NZONES, NPROFILE, RECORD_EVERY, END, RECORD, MODEL, BULLDOZE, WR_A0, WR_A1, \
    WR_THETA2, WR_N1, WR_LYASKO, WR_LAMBDA = range(30)
N_RP = 30
# MODEL: 0 the white paper's wheel model, 1 Wong-Reece; BULLDOZE: 1 if a leading wheel bulldozes (white paper);
# WR_*: the Wong-Reece options (a0, a1, rear angle, n1 of the slip-dependent exponent, Lyasko on, lambda)
MODEL_WHITE_PAPER, MODEL_WONG_REECE = 0, 1
# --- per-axle AP[b, a, :]
A_OFFSET, A_STIFFNESS, A_WHEELS = range(3)
N_AP = 3
# --- per-wheel WP[b, w, :]
W_DIAMETER, W_WIDTH, W_ROLLING, W_BRAKED_ROLLING, W_GROUSERS, W_GROUSER_HEIGHT, W_INERTIA, W_STALL, W_TOP, \
    W_EFFICIENCY, W_BRAKE, W_AXLE, W_LEAD, W_COUNT, W_POWER = range(15)
N_WP = 15
# W_LEAD: index of the first wheel of this wheel's group (identical wheels on one axle: one left/right pair
# is computed once); W_COUNT: wheels in the group (on the lead wheel, 0 on the others); W_POWER: the drive's
# rated power at the wheel, inf for no limit
# --- soil table ST[b, zone, :], the order of terrain.SOIL_FIELDS
S_KC, S_KPHI, S_N, S_C, S_PHI, S_GAMMA, S_K, S_NQ, S_NC, S_NGAMMA, S_KCB, S_KGAMMA = range(12)
# ... then the soil's constant trigonometry, computed once per zone: tan(phi), tan(pi/4 - phi/2) (eq. 19),
# tan(pi/4 + phi/2) (eq. 17)
S_TAN_PHI, S_TAN_RUPTURE, S_TAN_PASSIVE = range(12, 15)
N_SOIL = 15
# --- rover state SS[b, :]
X, V, INTEGRAL, LONGITUDINAL, STOP_INDEX, STOP_TIMER, STUCK_FOR, STEP, ACTIVE, TERMINATION, DURATION, \
    STUCK_POSITION, ELEVATION0, STATUS, ACTIVE_STEPS, CAPPED, STATUS_STEP, ITERATIONS, STALLED_FOR = range(19)
N_SS = 19
# --- per-wheel running sums AW[b, w, :]
E_BATTERY, E_MOTOR, E_SLIP, E_COMPACTION, E_BULLDOZING, E_ROLLING, E_BRAKE, SLIP_SUM, OVERLOADED, MAX_SINKAGE, \
    MOTOR_LIMITED, DRIVEN_STEPS, REG_ROLL, REG_STALL, REG_SLIP, REG_SPIN, WR_ENTRY = range(17)
N_AW = 17
# WR_ENTRY is state, not a sum: the Wong-Reece entry angle of the last step, where the next solve starts
# --- per-wheel channels of one step CH[w, :]
C_LOAD, C_SINKAGE, C_SLIP, C_THRUST, C_RESISTANCE, C_MOTOR, C_DEMAND, C_BRAKE, C_MAX_THRUST, C_COMPRESSION, \
    C_BULLDOZING, C_ROLLING, C_SAFE_LOAD, C_OVERLOADED, C_REGIME, C_P_MOTOR, C_P_BATTERY, C_P_SLIP, \
    C_P_COMPACTION, C_P_BULLDOZING, C_P_ROLLING, C_P_BRAKE, C_MOTOR_LIMITED, C_OMEGA, C_IDEAL, \
    C_LENGTH, C_AHEAD, C_BEHIND, C_ENTRY, C_SOIL_TORQUE = range(30)
N_CH = 30
# --- rover channels of one step CR[:]
R_SLOPE, R_TARGET, R_X, R_V, R_INTEGRAL, R_LONGITUDINAL, R_STOP_INDEX, R_STOP_TIMER, R_ITERATIONS, \
    R_CAPPED, R_PITCH = range(11)
N_CR = 11
# --- recorded rows: rover RR[b, row, :] and wheel RW[b, row, w, :]
REC_ROVER = ("time", "position", "elevation", "speed", "target_speed", "slope", "energy")
REC_WHEEL = ("normal_load", "sinkage", "slip", "tractive_force", "resistance", "motor_torque", "brake_torque",
             "angular_speed", "regime")

TERM_TIME_LIMIT, TERM_COMPLETED, TERM_STUCK, TERM_FAILED, TERM_STALLED = 0, 1, 2, 3, 4
TERMINATIONS = ("time_limit", "completed", "stuck", "failed", "stalled")
STATUS_QUANTITY = {1: "speed", 2: "angular_speed", 3: "position", 4: "normal_load", 5: "sinkage",
                   6: "energy"}
ROLL, STALL, SLIP, SPIN = 0, 1, 2, 3

_SERIES_BELOW = 1e-2   # as terramech.formulas.traction
_SLOPE_SERIES_BELOW = 0.05


# --------------------------------------------------------------------------- the wheel model (eqs. 7-27)


@njit(cache=True, error_model="numpy")
def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else x * 0.0)


@njit(cache=True, error_model="numpy")
def shear_factor(slip, contact_length, shear_modulus):
    """The slip bracket of eqs. (23)/(26), odd in slip: terramech.formulas.shear_displacement_factor."""
    x = abs(slip) * contact_length / shear_modulus
    if x >= _SERIES_BELOW:
        bracket = 1.0 + math.expm1(-x) / x
    else:
        bracket = x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x * (1.0 / 120.0 - x / 720.0))))
    return _sign(slip) * bracket


@njit(cache=True, error_model="numpy")
def bracket_and_slope(x):
    """Eq. (23)'s bracket 1 - (1 - exp(-x)) / x at x = |s| l / K, and its slope d/dx, sharing one expm1.

    The bracket as :func:`terramech.formulas.shear_displacement_factor` (its series below
    x = 1e-2); the slope (1 - (1 + x) exp(-x)) / x**2 as ``dynamics._shear_factor_slope``
    (its series 1/2 - x/3 + x**2/8 - x**3/30 below x = 0.05, where the closed form cancels).
    """
    e = math.expm1(-x) if x >= _SERIES_BELOW else 0.0
    if x >= _SERIES_BELOW:
        bracket = 1.0 + e / x
    else:
        bracket = x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x * (1.0 / 120.0 - x / 720.0))))
    if x >= _SLOPE_SERIES_BELOW:
        slope = (-e - x * math.exp(-x)) / (x * x)
    else:
        slope = 0.5 - x * (1.0 / 3.0 - x * (1.0 / 8.0 - x / 30.0))
    return bracket, slope


@njit(cache=True, error_model="numpy")
def wheel_forces(normal_load, diameter, width, rolling_coefficient, grouser_count, grouser_height, leading,
                 k_c, k_phi, n, cohesion, friction_angle, unit_weight, shear_modulus, N_q, N_c, N_gamma, K_c,
                 K_gamma):
    """One wheel on one soil at one load: the pipeline of ``WheelResistance.evaluate`` on floats.

    Returns (sinkage, contact_length, compression, bulldozing, rolling, total_resistance,
    ideal_tractive_force, max_tractive_force, safe_load, contact_angle, grousers_in_contact).
    """
    return _wheel_forces(normal_load, diameter, width, rolling_coefficient, grouser_count, grouser_height, leading,
                         k_c, k_phi, n, cohesion, friction_angle, unit_weight, shear_modulus, N_q, N_c, N_gamma,
                         K_c, K_gamma, math.tan(friction_angle), math.tan(0.25 * math.pi - 0.5 * friction_angle),
                         math.tan(0.25 * math.pi + 0.5 * friction_angle))


@njit(cache=True, error_model="numpy")
def _wheel_forces(normal_load, diameter, width, rolling_coefficient, grouser_count, grouser_height, leading,
                  k_c, k_phi, n, cohesion, friction_angle, unit_weight, shear_modulus, N_q, N_c, N_gamma, K_c,
                  K_gamma, tan_phi, tan_rupture, tan_passive):
    """:func:`wheel_forces` with the soil's constant tangents given (the kernel computes them once a zone)."""
    load = normal_load if normal_load >= 0.0 else 0.0
    # eq. (8)
    base = 3.0 * load / ((3.0 - n) * (k_c + width * k_phi) * math.sqrt(diameter))
    z = base ** (2.0 / (2.0 * n + 1.0))
    # eqs. (18), (24), A = b l
    ratio = 2.0 * z / diameter
    ratio = 0.0 if ratio < 0.0 else (1.0 if ratio > 1.0 else ratio)
    alpha = math.acos(1.0 - ratio)
    length = 0.5 * diameter * alpha
    area = length * width
    # eq. (11)
    bearing = cohesion * N_c + unit_weight * (z * N_q + 0.5 * width * N_gamma)
    safe = area * bearing
    # eq. (19)
    t = tan_rupture
    zz = z if z >= 0.0 else 0.0
    l0 = zz * t * t
    # eq. (27)
    n_g = grouser_count * length / (math.pi * diameter)
    # eq. (7)
    n1 = n + 1.0
    compression = (k_c + width * k_phi) * zz ** n1 / n1
    # eq. (17), leading wheels only
    if leading:
        wedge = 0.5 * width * (1.0 + tan_phi / math.tan(alpha)) if alpha > 0.0 else 0.0 * alpha
        front = wedge * (2.0 * zz * cohesion * K_c + unit_weight * zz * zz * K_gamma)
        bulldozing = (front + l0 * l0 * l0 * unit_weight / 3.0 * (0.5 * math.pi - friction_angle)
                      + cohesion * l0 * l0 * (1.0 + tan_passive))
    else:
        bulldozing = 0.0 * z
    # eq. (15)
    rolling = load * rolling_coefficient
    total = compression + bulldozing + rolling
    # eqs. (25) / (26)
    if grouser_height > 0.0:
        h_ratio = grouser_height / width
        side = 0.64 * h_ratio * math.atan2(width, grouser_height)
        ideal = area * cohesion * (1.0 + 2.0 * h_ratio * n_g) + load * tan_phi * (1.0 + side)
    else:
        ideal = area * cohesion + load * tan_phi
    most = ideal * shear_factor(1.0, length, shear_modulus)
    return z, length, compression, bulldozing, rolling, total, ideal, most, safe, alpha, n_g


@njit(cache=True, error_model="numpy")
def regularised_slip(speed, circumferential_speed, floor):
    """Slip (u - V) / max(|u|, |V|, floor) clipped to [-1, 1], with ds/du and ds/dV (dynamics.regularised_slip)."""
    u, v = circumferential_speed, speed
    au, av = abs(u), abs(v)
    scale = max(max(au, av), floor)
    s_raw = (u - v) / scale
    s = -1.0 if s_raw < -1.0 else (1.0 if s_raw > 1.0 else s_raw)
    inside = (1.0 if s == s_raw else 0.0) / scale
    ds_du = inside * (1.0 - (s * _sign(u) if (au >= av and au >= floor) else 0.0))
    ds_dv = inside * (-1.0 - (s * _sign(v) if (av > au and av >= floor) else 0.0))
    return s, ds_du, ds_dv


@njit(cache=True, error_model="numpy")
def _line(stall, omega, top, power):
    """The most torque the drive gives at the wheel (control.available_torque): its line, power-capped."""
    f = 1.0 - omega / top
    f = 0.0 if f < 0.0 else (1.0 if f > 1.0 else f)
    line = stall * f
    if omega > 0.0 and line * omega > power:   # never true for power = inf: no inf x 0, no division by 0
        return power / omega
    return line


@njit(cache=True, error_model="numpy")
def _line_slope(stall, omega, top, power):
    """d(_line)/d(omega) of the active branch (control.available_torque_slope)."""
    f = 1.0 - omega / top
    f = 0.0 if f < 0.0 else (1.0 if f > 1.0 else f)
    if omega > 0.0 and stall * f * omega > power:
        return -power / (omega * omega)
    return -stall / top if (omega > 0.0 and omega < top) else 0.0


# --------------------------------------------------------------------------- the Wong-Reece wheel model
# A scalar transcription of terramech.wong_reece: the same panels (two split at theta_m, a third for a braked
# wheel's feature), the same nodes, the same log-secant solve of the entry angle with the same bracketed
# fallback, in the same operation order; wr_wheel is held equal to WongReeceResistance.evaluate by the tests.
# In a step the stress field is frozen (decision D22): wr_nodes builds it at the step's start, wr_shear gives
# the shear's force and torque at a slip on it, with their slip derivatives.
#
# Everything compiled here lives in this module, constants included as literals: numba's cache is keyed by
# each function's own source file, so code or a constant imported from another module could change without
# the cached kernel noticing.  The literals are held equal to terramech.wong_reece's by the tests.

WR_NQ = 16                             # wong_reece.QUADRATURE_NODES
_WR_ENTRY_MAX = 0.5 * math.pi          # wong_reece._ENTRY_MAX
_WR_LOG_ENTRY_MAX = math.log(0.5 * math.pi)
_WR_LOAD_TOLERANCE = 1e-13             # wong_reece._LOAD_TOLERANCE
_WR_SECANT_STEPS = 8                   # wong_reece._SECANT_STEPS
_WR_ROOT_TOLERANCE = 1e-15             # wong_reece._ROOT_TOLERANCE
_WR_ROOT_ITERATIONS = 200              # wong_reece._ROOT_ITERATIONS
_WR_SPLIT_NEWTON = 8                   # wong_reece._SPLIT_NEWTON
_WR_SKID_FLOOR = 1e-12                 # wong_reece._SKID_FLOOR


def _wr_gauss_nodes(count):
    """wong_reece._nodes: Gauss-Legendre on [0, 1] after u = x^2 (3 - 2 x), nodes u and weights du."""
    x, w = np.polynomial.legendre.leggauss(count)
    x = 0.5 * (x + 1.0)
    w = 0.5 * w
    return x * x * (3.0 - 2.0 * x), w * 6.0 * x * (1.0 - x)


_WR_U, _WR_DU = _wr_gauss_nodes(WR_NQ)   # module constants: numba freezes them into the compiled code
MAX_NODES = 3 * WR_NQ
# rows of a wheel's node field F[w, row, node]
WRF_THETA, WRF_SIGMA_W, WRF_STRENGTH_W, WRF_SIN, WRF_COS = range(5)
N_WRF = 5
# its scalars P[w, :]
WRP_THETA1, WRP_COUNT, WRP_RS, WRP_K, WRP_B, WRP_MIRROR = range(6)
N_WRP = 6
# WRP_MIRROR: -1 for a wheel moving backwards at the step's start (its field is the forward one of the mirrored
# state: slip -s, forces and torque negated), else +1


@njit(cache=True, error_model="numpy")
def _wr_rho(slip):
    """V / (omega r): 1 - s driving, 1 / (1 + s) braked (decision D3)."""
    return 1.0 - slip if slip >= 0.0 else 1.0 / max(1.0 + slip, _WR_SKID_FLOOR)


@njit(cache=True, error_model="numpy")
def _wr_drho(slip):
    """d rho / d s."""
    if slip >= 0.0:
        return -1.0
    q = max(1.0 + slip, _WR_SKID_FLOOR)
    return -1.0 / (q * q)


@njit(cache=True, error_model="numpy")
def _wr_sigma(cos_e, t1, n, mult, r, k):
    d = cos_e - math.cos(t1)
    d = d if d > 0.0 else 0.0
    d *= r / mult
    if n != 1.0:
        d = d ** n
    return d * k


@njit(cache=True, error_model="numpy")
def _wr_split(t1, rho, r, r_s, K, theta2):
    """terramech.wong_reece._braked_split for one state: the split angle, or nan for none."""
    slope = rho * r * math.cos(t1) - r_s
    if slope > 0.0:
        width = K / slope
        return t1 - min(20.0 * width, 0.5 * (t1 - theta2))
    rr = rho * r
    top = math.acos(min(r_s / rr, 1.0))
    hi = min(top, t1)
    theta = theta2
    if not r_s * (t1 - theta) - rr * (math.sin(t1) - math.sin(theta)) < 0.0:
        return math.nan
    for _ in range(_WR_SPLIT_NEWTON):
        slope_j = rr * math.cos(theta) - r_s
        j = r_s * (t1 - theta) - rr * (math.sin(t1) - math.sin(theta))
        theta = theta - j / (slope_j if slope_j > 0.0 else math.inf)
        theta = theta2 if theta < theta2 else (hi if theta > hi else theta)
    return theta


@njit(cache=True, error_model="numpy")
def wr_nodes(t1, rho, ratio, n, mult, k, c, tan_phi, r, theta2, K, r_s, field):
    """Fill ``field`` (N_FIELD, MAX_NODES) with the rule's nodes at entry angle t1; returns the node count.

    Rows: theta, sigma dtheta, (c + sigma tan phi) dtheta, sin theta, cos theta.
    """
    theta2 = max(theta2, -t1)                # no rebound above the surface (decision D21)
    tm = ratio * t1
    split = _wr_split(t1, rho, r, r_s, K, theta2) if rho > 1.0 else math.nan
    if split != split:                       # two panels: front from theta_1 down, rear from theta_2 up
        span_f = t1 - tm
        span_r = tm - theta2
        for i in range(WR_NQ):
            th = t1 - span_f * _WR_U[i]
            cs = math.cos(th)
            sg = _wr_sigma(cs, t1, n, mult, r, k)
            st = c + sg * tan_phi
            wf = span_f * _WR_DU[i]
            wr = span_r * _WR_DU[i]
            field[WRF_THETA, i] = th
            field[WRF_SIGMA_W, i] = sg * wf
            field[WRF_STRENGTH_W, i] = st * wf
            field[WRF_SIN, i] = math.sin(th)
            field[WRF_COS, i] = cs
            th_r = theta2 + span_r * _WR_U[i]
            field[WRF_THETA, WR_NQ + i] = th_r
            field[WRF_SIGMA_W, WR_NQ + i] = sg * wr
            field[WRF_STRENGTH_W, WR_NQ + i] = st * wr
            field[WRF_SIN, WR_NQ + i] = math.sin(th_r)
            field[WRF_COS, WR_NQ + i] = math.cos(th_r)
        return 2 * WR_NQ
    e1 = min(tm, split)
    e2 = max(tm, split)
    lower = (theta2, e1, e2)
    upper = (e1, e2, t1)
    for p in range(3):
        span = upper[p] - lower[p]
        for i in range(WR_NQ):
            th = upper[p] - span * _WR_U[i]
            cs = math.cos(th)
            if th >= tm:
                ce = cs
            else:
                ce = math.cos(t1 - (th - theta2) / max(tm - theta2, 1e-300) * (t1 - tm))
            sg = _wr_sigma(ce, t1, n, mult, r, k)
            w = span * _WR_DU[i]
            m = p * WR_NQ + i
            field[WRF_THETA, m] = th
            field[WRF_SIGMA_W, m] = sg * w
            field[WRF_STRENGTH_W, m] = (c + sg * tan_phi) * w
            field[WRF_SIN, m] = math.sin(th)
            field[WRF_COS, m] = cs
    return 3 * WR_NQ


@njit(cache=True, error_model="numpy")
def _wr_sums(field, count, t1, rho, r, r_s, K, b, load_only):
    """(W, tractive, resistance, torque) from a node field at shear slip rho (wong_reece._wr_sums)."""
    sin1 = math.sin(t1)
    a = r_s / K
    g = (r / K) * rho
    sw = 0.0
    cw = 0.0
    ft = 0.0
    rs = 0.0
    tq = 0.0
    for m in range(count):
        j = (t1 - field[WRF_THETA, m]) * a - g * (sin1 - field[WRF_SIN, m])
        tau = math.copysign(math.expm1(-abs(j)), j) * field[WRF_STRENGTH_W, m]
        sw += field[WRF_SIGMA_W, m] * field[WRF_COS, m]
        cw += tau * field[WRF_SIN, m]
        if not load_only:
            ft += tau * field[WRF_COS, m]
            rs += field[WRF_SIGMA_W, m] * field[WRF_SIN, m]
            tq += tau
    rb = r * b
    sb = r_s * b
    return rb * sw + sb * cw, sb * ft, rb * rs, r_s * sb * tq


@njit(cache=True, error_model="numpy")
def _wr_load(t1, rho, ratio, n, mult, k, c, tan_phi, r, theta2, K, r_s, b, field):
    count = wr_nodes(t1, rho, ratio, n, mult, k, c, tan_phi, r, theta2, K, r_s, field)
    return _wr_sums(field, count, t1, rho, r, r_s, K, b, True)[0]


@njit(cache=True, error_model="numpy")
def _wr_entry_angle(load, rho, ratio, n, mult, k, c, tan_phi, r, theta2, K, r_s, b, diameter, k_plate, guess, field):
    """wong_reece._wr_entry_angle for one state: (theta_1, embedded).  ``guess`` > 0 replaces eq. (8)'s start."""
    if guess > 0.0:
        x_prev = math.log(guess)
    else:
        z = (3.0 * load / ((3.0 - n) * k_plate * math.sqrt(diameter))) ** (2.0 / (2.0 * n + 1.0))
        z = z * mult
        x_prev = math.log(max(2.0 * math.asin(min(math.sqrt(z / diameter), 1.0)), 1e-150))
    w = _wr_load(math.exp(x_prev), rho, ratio, n, mult, k, c, tan_phi, r, theta2, K, r_s, b, field)
    y_prev = math.log(max(w, 1e-300) / load)
    x = x_prev - y_prev / (2.0 * n + 1.0)
    settled = False
    for _ in range(_WR_SECANT_STEPS):
        if x > _WR_LOG_ENTRY_MAX:
            break
        theta = math.exp(min(x, _WR_LOG_ENTRY_MAX))
        w = _wr_load(theta, rho, ratio, n, mult, k, c, tan_phi, r, theta2, K, r_s, b, field)
        y = math.log(max(w, 1e-300) / load)
        if abs(y) <= _WR_LOAD_TOLERANCE:
            settled = True
            break
        change = y - y_prev
        if change == 0.0:
            break
        step = y * (x - x_prev) / change
        if not math.isfinite(step):
            break
        x_prev = x
        y_prev = y
        x = x - step
    if settled:
        return math.exp(min(x, _WR_LOG_ENTRY_MAX)), False
    # the bracketed fallback (wong_reece._bracketed)
    lo = 0.0
    f_lo = -load
    hi = _WR_ENTRY_MAX
    f_hi = _wr_load(hi, rho, ratio, n, mult, k, c, tan_phi, r, theta2, K, r_s, b, field) - load
    if f_hi < 0.0:
        return _WR_ENTRY_MAX, True
    theta = 0.5 * (lo + hi)
    side = 0.0
    for _ in range(_WR_ROOT_ITERATIONS):
        x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        if not (x > lo and x < hi):
            x = 0.5 * (lo + hi)
        fx = _wr_load(x, rho, ratio, n, mult, k, c, tan_phi, r, theta2, K, r_s, b, field) - load
        theta = x
        if fx > 0.0:
            hi, f_hi = x, fx
            if side < 0.0:
                f_lo = 0.5 * f_lo
            side = -1.0
        else:
            lo, f_lo = x, fx
            if side > 0.0:
                f_hi = 0.5 * f_hi
            side = 1.0
        if fx == 0.0 or hi - lo <= _WR_ROOT_TOLERANCE * _WR_ENTRY_MAX or abs(fx) <= _WR_LOAD_TOLERANCE * load:
            break
    return theta, False


@njit(cache=True, error_model="numpy")
def wr_state_parameters(slip, n0, n1, lyasko, a0, a1):
    """(rho, ratio, n, multiplier) of the model at a slip (WongReeceResistance._parameters)."""
    n = n0 + n1 * abs(slip) if n1 != 0.0 else n0
    mult = 1.0
    if lyasko:
        a = slip if slip > 0.0 else 0.0
        mult = (1.0 + a) / (1.0 - 0.5 * a)
    return _wr_rho(slip), a0 + a1 * slip, n, mult


@njit(cache=True, error_model="numpy")
def wr_wheel(load, slip, diameter, width, grouser_height, k_c, k_phi, n0, c, phi, K, a0, a1, theta2, n1, lyasko,
          grouser_factor, guess, field):
    """One state of WongReeceResistance.evaluate: (entry_angle, sinkage, tractive, resistance, torque, embedded).

    Leaves the node field of the solved state in ``field`` (its count is the return's
    last item).  ``guess`` > 0 starts the solve from that entry angle (the simulator's
    previous step) instead of eq. (8)'s sinkage.
    """
    r = 0.5 * diameter
    r_s = r + grouser_factor * grouser_height
    rho, ratio, n, mult = wr_state_parameters(slip, n0, n1, lyasko, a0, a1)
    k = k_c / width + k_phi
    tan_phi = math.tan(phi)
    if not load > 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0, False, 0
    t1, embedded = _wr_entry_angle(load, rho, ratio, n, mult, k, c, tan_phi, r, theta2, K, r_s, width, diameter,
                                k_c + width * k_phi, guess, field)
    count = wr_nodes(t1, rho, ratio, n, mult, k, c, tan_phi, r, theta2, K, r_s, field)
    _w, ft, rs, tq = _wr_sums(field, count, t1, rho, r, r_s, K, width, False)
    return t1, r * (1.0 - math.cos(t1)), ft, rs, tq, embedded, count


@njit(cache=True, error_model="numpy")
def wr_shear(field, count, t1, slip, r, r_s, K, b):
    """At a slip, on a frozen node field: (tractive, d tractive / ds, torque, d torque / ds)."""
    rho = _wr_rho(slip)
    drho = _wr_drho(slip)
    sin1 = math.sin(t1)
    a = r_s / K
    g = (r / K) * rho
    dg = (r / K) * drho
    ft = 0.0
    dft = 0.0
    tq = 0.0
    dtq = 0.0
    for m in range(count):
        gap_sin = sin1 - field[WRF_SIN, m]
        j = (t1 - field[WRF_THETA, m]) * a - g * gap_sin
        e = math.expm1(-abs(j))
        tau = math.copysign(e, j) * field[WRF_STRENGTH_W, m]
        # d tau / ds = strength exp(-|j|) dj/ds (tau rises with j on both sides), dj/ds = -(r / K) rho' gap_sin
        dtau = field[WRF_STRENGTH_W, m] * (1.0 + e) * (-dg * gap_sin)
        ft += tau * field[WRF_COS, m]
        dft += dtau * field[WRF_COS, m]
        tq += tau
        dtq += dtau
    sb = r_s * b
    return sb * ft, sb * dft, r_s * sb * tq, r_s * sb * dtq



# --------------------------------------------------------------------------- the rover


@njit(cache=True, error_model="numpy")
def axle_loads(fz, moment, axle_offset, axle_stiffness, n_axles, active, loads):
    """Axle loads of the rigid chassis on springs with lift-off (vehicle.normal_loads), into ``loads``.

    ``fz`` is the weight normal to the ground, ``moment`` the sum of x_i N_i the load
    transfer asks for; ``active`` is scratch.
    """
    for a in range(n_axles):
        active[a] = True
    for _ in range(n_axles):
        s0 = 0.0
        s1 = 0.0
        s2 = 0.0
        for a in range(n_axles):
            ka = axle_stiffness[a] if active[a] else 0.0
            s0 += ka
            s1 += ka * axle_offset[a]
            s2 += ka * axle_offset[a] * axle_offset[a]
        det = s0 * s2 - s1 * s1
        if det <= 1e-12 * s0 * s2:
            heave = fz / max(s0, 1e-300)
            pitch = 0.0
        else:
            heave = (fz * s2 - moment * s1) / det
            pitch = (moment * s0 - fz * s1) / det
        worst = -1
        worst_load = math.inf
        for a in range(n_axles):
            ka = axle_stiffness[a] if active[a] else 0.0
            loads[a] = ka * (heave + pitch * axle_offset[a])
            if active[a] and loads[a] < 0.0 and loads[a] < worst_load:
                worst_load = loads[a]
                worst = a
        if worst < 0:
            break
        active[worst] = False
    for a in range(n_axles):
        if loads[a] < 0.0:
            loads[a] = 0.0


@njit(cache=True, error_model="numpy")
def _index_right(values, count, x):
    """searchsorted(values[:count], x, side='right') - 1, clipped to [0, count - 1]."""
    lo, hi = 0, count
    while lo < hi:
        mid = (lo + hi) // 2
        if x < values[mid]:
            hi = mid
        else:
            lo = mid + 1
    i = lo - 1
    return 0 if i < 0 else (count - 1 if i > count - 1 else i)


@njit(cache=True, error_model="numpy")
def _interp(x, xs, ys, count):
    """np.interp(x, xs[:count], ys[:count]): linear, clamped at the ends."""
    if x <= xs[0]:
        return ys[0]
    if x >= xs[count - 1]:
        return ys[count - 1]
    j = _index_right(xs, count, x)
    slope = (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j])
    return slope * (x - xs[j]) + ys[j]


@njit(cache=True, error_model="numpy")
def _ground(x, xs, ys, count):
    """Terrain.ground_at: the profile, its end segments extended beyond the path."""
    j = _index_right(xs, count, x)
    j = j if j < count - 1 else count - 2
    return (ys[j + 1] - ys[j]) / (xs[j + 1] - xs[j]) * (x - xs[j]) + ys[j]


# --------------------------------------------------------------------------- one step


@njit(cache=True, error_model="numpy")
def _wong_reece_at_step_start(b, w, load, v, om, floor, coefficient, rp, wp, soil, zone, aw, ch, field, wrp):
    """A Wong-Reece wheel at the start of a step: its entry angle and frozen stress field, and its channels.

    The entry angle is solved at the step's load and the slip the wheel starts the step
    with, from the last step's angle; the normal stress on the nodes then stays for the
    step (decision D20).  The soil's resistance (the normal stress's horizontal part) is
    the Coulomb resistance of the implicit step, with the wheel's rolling friction (eq. 15);
    there is no bulldozing term.
    """
    diameter = wp[b, w, W_DIAMETER]
    width = wp[b, w, W_WIDTH]
    r = 0.5 * diameter
    s0, _du, _dv = regularised_slip(v, om * r, floor)
    # a wheel moving backwards is the mirror image of one moving forwards: (V, omega) -> (-V, -omega) turns s
    # into -s and every force and torque into its negative
    mirror = -1.0 if v < 0.0 else 1.0
    s0 = mirror * s0
    r_s = r + rp[b, WR_LAMBDA] * wp[b, w, W_GROUSER_HEIGHT]
    K = soil[b, zone, S_K]
    t1, z, _ft, rs, _tq, _emb, count = wr_wheel(
        load, s0, diameter, width, wp[b, w, W_GROUSER_HEIGHT], soil[b, zone, S_KC], soil[b, zone, S_KPHI],
        soil[b, zone, S_N], soil[b, zone, S_C], soil[b, zone, S_PHI], K, rp[b, WR_A0], rp[b, WR_A1],
        rp[b, WR_THETA2], rp[b, WR_N1], rp[b, WR_LYASKO] > 0.0, rp[b, WR_LAMBDA], aw[b, w, WR_ENTRY], field[w])
    wrp[w, WRP_THETA1] = t1
    wrp[w, WRP_COUNT] = count
    wrp[w, WRP_MIRROR] = mirror
    wrp[w, WRP_RS] = r_s
    wrp[w, WRP_K] = K
    wrp[w, WRP_B] = width
    # the most torque the soil resists at this load: full slip on the same field
    most_torque = wr_shear(field[w], count, t1, 1.0, r, r_s, K, width)[2] if count > 0 else 0.0
    length = r * (t1 - max(rp[b, WR_THETA2], -t1))
    bearing = soil[b, zone, S_C] * soil[b, zone, S_NC] + soil[b, zone, S_GAMMA] * (
        z * soil[b, zone, S_NQ] + 0.5 * width * soil[b, zone, S_NGAMMA])
    safe = length * width * bearing                     # eq. (11) on this model's contact
    roll = (load if load > 0.0 else 0.0) * coefficient  # eq. (15)
    ch[w, C_LOAD] = load
    ch[w, C_SINKAGE] = z
    ch[w, C_ENTRY] = t1
    ch[w, C_COMPRESSION] = rs
    ch[w, C_BULLDOZING] = 0.0
    ch[w, C_ROLLING] = roll
    ch[w, C_AHEAD] = rs + roll
    ch[w, C_BEHIND] = rs + roll
    ch[w, C_MAX_THRUST] = most_torque / r
    ch[w, C_SAFE_LOAD] = safe
    ch[w, C_OVERLOADED] = 1.0 if load > safe else 0.0
    ch[w, C_IDEAL] = 0.0
    ch[w, C_LENGTH] = length


@njit(cache=True, error_model="numpy")
def _advance(b, rp, ap, wp, tdist, telev, tslope, zstart, soil, pdist, pspeed, spos, sdur, ss, omega, aw, ch, cr,
             axle_load, axle_active, q0s, diag, hold, ideal, length, shear, radius, leading_w, field, wrp):
    """One step of rover b from (ss[b], omega[b]); channels into ch (W, N_CH) and cr (N_CR,).

    Does not change ss, omega or aw: the caller commits cr's new state.  Each group of
    identical wheels (W_LEAD, W_COUNT) is computed once, on its lead wheel, and counted
    W_COUNT times in the chassis sums; the others copy its channels at the end.
    """
    nw = int(rp[b, NWHEELS])
    na = int(rp[b, NAXLES])
    dt = rp[b, DT]
    m = rp[b, MASS]
    weight = m * rp[b, GRAVITY]
    floor = rp[b, FLOOR]
    x = ss[b, X]
    v = ss[b, V]
    npts = int(rp[b, NPOINTS])
    # --- observe: slope under the centre of mass, chassis pitch axle to axle
    segment = _index_right(tdist[b], npts, x)
    slope = tslope[b, segment if segment < npts - 1 else npts - 2]
    front = x + ap[b, na - 1, A_OFFSET]
    rear = x + ap[b, 0, A_OFFSET]
    pitch = math.atan((_ground(front, tdist[b], telev[b], npts) - _ground(rear, tdist[b], telev[b], npts))
                      / (front - rear))
    # --- stops of the speed profile
    stop_index = int(ss[b, STOP_INDEX])
    timer = ss[b, STOP_TIMER]
    hold_speed = rp[b, HOLD]
    stopping = x >= spos[b, stop_index]
    if stopping and abs(v) < hold_speed:
        timer = timer + dt
    if stopping and timer >= sdur[b, stop_index]:
        stopping = False
        stop_index += 1
        timer = 0.0
    # --- control: PI with anti-windup, brakes
    if stopping:
        target = 0.0
    else:
        target = pspeed[b, _index_right(pdist[b], int(rp[b, NPROFILE]), x)]
    error = target - v
    u = rp[b, KP] * error + rp[b, KI] * ss[b, INTEGRAL]
    parking = target <= 0.0 and abs(v) < hold_speed
    high = error > 0.0
    low = error < 0.0
    for w in range(nw):
        if wp[b, w, W_COUNT] == 0.0:
            continue
        stall = wp[b, w, W_STALL]
        brake_max = wp[b, w, W_BRAKE]
        demand = 0.0 if u < 0.0 else (stall if u > stall else u)
        brake = 0.0 if -u < 0.0 else (brake_max if -u > brake_max else -u)
        if parking:
            brake = brake_max
            demand = 0.0
        available = _line(stall, omega[b, w], wp[b, w, W_TOP], wp[b, w, W_POWER])
        if stall > 0.0 and not u >= available:
            high = False
        if not -u >= brake_max:
            low = False
        ch[w, C_DEMAND] = demand
        ch[w, C_BRAKE] = brake
    integral_rate = 0.0 if (high or low) else error
    # --- loads (quasi-static balance, lift-off)
    fz = weight * math.cos(pitch)
    moment = -(rp[b, COM_HEIGHT] * ss[b, LONGITUDINAL])
    axle_loads(fz, moment, ap[b, :, A_OFFSET], ap[b, :, A_STIFFNESS], na, axle_active, axle_load)
    # --- the soil's answer at those loads (eqs. 7-27); both end axles' bulldozing as if leading: the
    # implicit step decides the direction, and with it the leading axle (decision D13)
    nz = int(rp[b, NZONES])
    wong_reece = rp[b, MODEL] == MODEL_WONG_REECE
    bulldoze = rp[b, BULLDOZE] > 0.0
    resistance_ahead = 0.0
    resistance_behind = 0.0
    for w in range(nw):
        count = wp[b, w, W_COUNT]
        if count == 0.0:
            continue
        a = int(wp[b, w, W_AXLE])
        load = axle_load[a] / ap[b, a, A_WHEELS]
        zone = _index_right(zstart[b], nz, x + ap[b, a, A_OFFSET]) if nz > 1 else 0
        brake_max = wp[b, w, W_BRAKE]
        fraction = ch[w, C_BRAKE] / brake_max if brake_max > 0.0 else 0.0
        coefficient = wp[b, w, W_ROLLING] + (wp[b, w, W_BRAKED_ROLLING] - wp[b, w, W_ROLLING]) * fraction
        leading_w[w] = (a == na - 1 or a == 0) and bulldoze
        if wong_reece:
            _wong_reece_at_step_start(b, w, load, v, omega[b, w], floor, coefficient, rp, wp, soil, zone, aw, ch,
                                      field, wrp)
            shear[w] = soil[b, zone, S_K]
            radius[w] = 0.5 * wp[b, w, W_DIAMETER]
            hold[w] = dt * ch[w, C_BRAKE]
            resistance_ahead += count * ch[w, C_AHEAD]
            resistance_behind += count * ch[w, C_BEHIND]
            continue
        z, l, comp, bull, roll, _total, h_ideal, most, safe, alpha, n_g = _wheel_forces(
            load, wp[b, w, W_DIAMETER], wp[b, w, W_WIDTH], coefficient, wp[b, w, W_GROUSERS],
            wp[b, w, W_GROUSER_HEIGHT], leading_w[w], soil[b, zone, S_KC], soil[b, zone, S_KPHI],
            soil[b, zone, S_N], soil[b, zone, S_C], soil[b, zone, S_PHI], soil[b, zone, S_GAMMA],
            soil[b, zone, S_K], soil[b, zone, S_NQ], soil[b, zone, S_NC], soil[b, zone, S_NGAMMA],
            soil[b, zone, S_KCB], soil[b, zone, S_KGAMMA], soil[b, zone, S_TAN_PHI], soil[b, zone, S_TAN_RUPTURE],
            soil[b, zone, S_TAN_PASSIVE])
        ch[w, C_LOAD] = load
        ch[w, C_SINKAGE] = z
        ch[w, C_COMPRESSION] = comp
        ch[w, C_BULLDOZING] = bull
        ch[w, C_ROLLING] = roll
        ch[w, C_AHEAD] = comp + (bull if a == na - 1 else 0.0) + roll
        ch[w, C_BEHIND] = comp + (bull if a == 0 else 0.0) + roll
        ch[w, C_MAX_THRUST] = most
        ch[w, C_SAFE_LOAD] = safe
        ch[w, C_OVERLOADED] = 1.0 if load > safe else 0.0
        ch[w, C_IDEAL] = h_ideal
        ch[w, C_LENGTH] = l
        ideal[w] = h_ideal
        length[w] = l
        shear[w] = soil[b, zone, S_K]
        radius[w] = 0.5 * wp[b, w, W_DIAMETER]
        hold[w] = dt * ch[w, C_BRAKE]
        resistance_ahead += count * ch[w, C_AHEAD]
        resistance_behind += count * ch[w, C_BEHIND]
    gravity_force = weight * math.sin(slope)
    # --- integrate: backward Euler by semi-smooth Newton (dynamics._implicit_step)
    v_new = v
    for w in range(nw):
        ch[w, C_OMEGA] = omega[b, w]
        ch[w, C_SLIP] = 0.0   # the previous iterate's slip
    tol = rp[b, TOL]
    cap = int(rp[b, CAP])
    converged = False
    iterations = 0
    pushed = 0.0
    for it in range(cap):
        iterations = it + 1
        lhs_sum = 0.0
        rhs_sum = 0.0
        for w in range(nw):
            count = wp[b, w, W_COUNT]
            if count == 0.0:
                continue
            r = radius[w]
            om = ch[w, C_OMEGA]
            s, ds_du, ds_dv = regularised_slip(v_new, om * r, floor)
            if it > 0 and s * ch[w, C_SLIP] < 0.0:
                om = v_new / r
                ch[w, C_OMEGA] = om
                s, ds_du, ds_dv = regularised_slip(v_new, om * r, floor)
            ch[w, C_SLIP] = s
            if wong_reece:   # the shear's force and torque on the step's frozen stress field
                mirror = wrp[w, WRP_MIRROR]
                thrust, slope_h, soil_torque, slope_t = wr_shear(field[w], int(wrp[w, WRP_COUNT]),
                                                                 wrp[w, WRP_THETA1], mirror * s, r, wrp[w, WRP_RS],
                                                                 wrp[w, WRP_K], wrp[w, WRP_B])
                thrust *= mirror          # the slopes d/ds keep their sign: mirror * mirror = 1
                soil_torque *= mirror
                aa = slope_h * ds_du * r
                cc = -slope_h * ds_dv
                at = slope_t * ds_du * r
                ct = -slope_t * ds_dv
            else:            # eq. (23)/(26): H(s), and the torque r H
                bracket, factor_slope = bracket_and_slope(abs(s) * length[w] / shear[w])
                thrust = ideal[w] * (_sign(s) * bracket)
                slope_h = ideal[w] * factor_slope * (length[w] / shear[w])
                aa = slope_h * ds_du * r
                cc = -slope_h * ds_dv
                soil_torque = r * thrust
                at = r * aa
                ct = r * cc
            stall = wp[b, w, W_STALL]
            top = wp[b, w, W_TOP]
            power = wp[b, w, W_POWER]
            line = _line(stall, om, top, power)
            demand = ch[w, C_DEMAND]
            g = _line_slope(stall, om, top, power) if line < demand else 0.0
            torque = demand if demand <= line else line
            inertia = wp[b, w, W_INERTIA]
            dg = inertia + dt * at - dt * g
            q0 = inertia * omega[b, w] + dt * (torque - g * om) - dt * (soil_torque - at * om + ct * v_new)
            q_now = q0 + dt * ct * v_new
            if abs(q_now) > hold[w]:
                beta = dt * ct / dg
                alpha = (q0 - hold[w] * _sign(q_now)) / dg
            else:
                beta = 0.0
                alpha = 0.0
            lhs_sum += count * (cc - aa * beta)
            rhs_sum += count * (thrust - aa * om + cc * v_new + aa * alpha)
            q0s[w] = q0
            diag[w] = dg
            ch[w, C_P_MOTOR] = ct   # scratch: the torque's c of this iterate
        lhs = m + dt * lhs_sum
        rhs = m * v + dt * (rhs_sum - gravity_force)
        pushed = rhs
        ahead = rhs - dt * resistance_ahead
        behind = -rhs - dt * resistance_behind
        v_next = ahead / lhs if ahead > 0.0 else (-behind / lhs if behind > 0.0 else 0.0)
        change = abs(v_next - v_new)
        for w in range(nw):
            if wp[b, w, W_COUNT] == 0.0:
                continue
            r = radius[w]
            q = q0s[w] + dt * ch[w, C_P_MOTOR] * v_next
            excess = abs(q) - hold[w]
            om_next = _sign(q) * (excess if excess > 0.0 else 0.0) / diag[w]
            d = abs(om_next - ch[w, C_OMEGA]) * r
            if d > change:
                change = d
            ch[w, C_OMEGA] = om_next
        v_new = v_next
        if change <= tol:
            converged = True
            break
    # --- the direction it moved (at rest: was pushed), its leading axle and resistance
    forward = v_new > 0.0 or (v_new == 0.0 and pushed >= 0.0)
    total_resistance = resistance_ahead if forward else resistance_behind
    leading_axle = na - 1 if forward else 0
    for w in range(nw):
        if wp[b, w, W_COUNT] == 0.0:
            continue
        ch[w, C_RESISTANCE] = ch[w, C_AHEAD] if forward else ch[w, C_BEHIND]
        if int(wp[b, w, W_AXLE]) != leading_axle:
            ch[w, C_BULLDOZING] = 0.0
    # --- the new state's forces, torques and regimes
    thrust_sum = 0.0
    for w in range(nw):
        count = wp[b, w, W_COUNT]
        if count == 0.0:
            continue
        r = radius[w]
        om = ch[w, C_OMEGA]
        s, _du, _dv = regularised_slip(v_new, om * r, floor)
        ch[w, C_SLIP] = s
        if wong_reece:
            mirror = wrp[w, WRP_MIRROR]
            f_t, _df, t_s, _dt = wr_shear(field[w], int(wrp[w, WRP_COUNT]), wrp[w, WRP_THETA1], mirror * s, r,
                                          wrp[w, WRP_RS], wrp[w, WRP_K], wrp[w, WRP_B])
            ch[w, C_THRUST] = mirror * f_t
            ch[w, C_SOIL_TORQUE] = mirror * t_s
        else:
            ch[w, C_THRUST] = ideal[w] * shear_factor(s, length[w], shear[w])
            ch[w, C_SOIL_TORQUE] = r * ch[w, C_THRUST]
        thrust_sum += count * ch[w, C_THRUST]
        line = _line(wp[b, w, W_STALL], om, wp[b, w, W_TOP], wp[b, w, W_POWER])
        demand = ch[w, C_DEMAND]
        ch[w, C_MOTOR] = demand if demand <= line else line
        ch[w, C_MOTOR_LIMITED] = 1.0 if (demand > line and wp[b, w, W_STALL] > 0.0) else 0.0
    moving = v_new > rp[b, MOVING]
    thrust_wins = thrust_sum > total_resistance + gravity_force
    av = abs(v_new)
    for w in range(nw):
        if wp[b, w, W_COUNT] == 0.0:
            continue
        r = radius[w]
        om = ch[w, C_OMEGA]
        motor = ch[w, C_MOTOR]
        traction = r * ch[w, C_MAX_THRUST]
        over = motor > (1.0 - REGIME_TOLERANCE) * traction and motor > 0.0
        propels = motor > ch[w, C_BRAKE] and (moving or thrust_wins)
        if over:
            ch[w, C_REGIME] = SLIP if propels else SPIN
        else:
            ch[w, C_REGIME] = ROLL if propels else STALL
        p = motor * om
        ch[w, C_P_MOTOR] = p
        ch[w, C_P_BATTERY] = (p if p > 0.0 else 0.0) / wp[b, w, W_EFFICIENCY]
        if wong_reece:   # torque in minus the shear's work on the rover
            ch[w, C_P_SLIP] = ch[w, C_SOIL_TORQUE] * om - ch[w, C_THRUST] * v_new
        else:
            ch[w, C_P_SLIP] = ch[w, C_THRUST] * (om * r - v_new)
        ch[w, C_P_COMPACTION] = ch[w, C_COMPRESSION] * av
        ch[w, C_P_BULLDOZING] = ch[w, C_BULLDOZING] * av
        ch[w, C_P_ROLLING] = ch[w, C_ROLLING] * av
        ch[w, C_P_BRAKE] = ch[w, C_BRAKE] * abs(om)
    for w in range(nw):   # the other wheels of each group: the lead wheel's channels
        lead = int(wp[b, w, W_LEAD])
        if lead != w:
            for c in range(N_CH):
                ch[w, c] = ch[lead, c]
    cr[R_SLOPE] = slope
    cr[R_PITCH] = pitch
    cr[R_TARGET] = target
    cr[R_V] = v_new
    cr[R_X] = x + dt * v_new * math.cos(slope)
    cr[R_INTEGRAL] = ss[b, INTEGRAL] + dt * integral_rate
    cr[R_LONGITUDINAL] = m * (v_new - v) / dt + gravity_force
    cr[R_STOP_INDEX] = stop_index
    cr[R_STOP_TIMER] = timer
    cr[R_ITERATIONS] = iterations
    cr[R_CAPPED] = 0.0 if converged else 1.0


@njit(cache=True, error_model="numpy")
def _status(cr, ch, nw):
    """0 if the step's state is finite, else the code of the first non-finite quantity (STATUS_QUANTITY)."""
    if not math.isfinite(cr[R_V]):
        return 1
    for w in range(nw):
        if not math.isfinite(ch[w, C_OMEGA]):
            return 2
    if not math.isfinite(cr[R_X]):
        return 3
    for w in range(nw):
        if not math.isfinite(ch[w, C_LOAD]):
            return 4
        if not math.isfinite(ch[w, C_SINKAGE]):
            return 5
        if not math.isfinite(ch[w, C_P_BATTERY]):
            return 6
    return 0


@njit(cache=True, error_model="numpy")
def _run_rover(b, k_end, rp, ap, wp, tdist, telev, tslope, zstart, soil, pdist, pspeed, spos, sdur, ss, omega, aw,
               rr, rw):
    nw = int(rp[b, NWHEELS])
    na = int(rp[b, NAXLES])
    dt = rp[b, DT]
    ch = np.zeros((nw, N_CH))
    cr = np.zeros(N_CR)
    axle_load = np.zeros(na)
    axle_active = np.zeros(na, dtype=np.bool_)
    q0s = np.zeros(nw)
    diag = np.zeros(nw)
    hold = np.zeros(nw)
    ideal = np.zeros(nw)
    length = np.zeros(nw)
    shear = np.zeros(nw)
    radius = np.zeros(nw)
    leading_w = np.zeros(nw, dtype=np.bool_)
    # the Wong-Reece node fields: a rover on the white paper's model never touches them
    field = np.zeros((nw, N_WRF, MAX_NODES if rp[b, MODEL] == MODEL_WONG_REECE else 1))
    wrp = np.zeros((nw, N_WRP))
    npts = int(rp[b, NPOINTS])
    record = rp[b, RECORD] > 0.0
    every = int(rp[b, RECORD_EVERY])
    last = int(rp[b, NSTEPS])
    stop = k_end if k_end < last else last
    k = int(ss[b, STEP])
    while k < stop and ss[b, ACTIVE] > 0.0:
        _advance(b, rp, ap, wp, tdist, telev, tslope, zstart, soil, pdist, pspeed, spos, sdur, ss, omega, aw, ch,
                 cr, axle_load, axle_active, q0s, diag, hold, ideal, length, shear, radius, leading_w, field, wrp)
        status = _status(cr, ch, nw)
        if status != 0:
            ss[b, STATUS] = status
            ss[b, STATUS_STEP] = k
            ss[b, ACTIVE] = 0.0
            ss[b, TERMINATION] = TERM_FAILED
            break
        # --- commit the state
        time = (k + 1) * dt
        ss[b, X] = cr[R_X]
        ss[b, V] = cr[R_V]
        ss[b, INTEGRAL] = cr[R_INTEGRAL]
        ss[b, LONGITUDINAL] = cr[R_LONGITUDINAL]
        ss[b, STOP_INDEX] = cr[R_STOP_INDEX]
        ss[b, STOP_TIMER] = cr[R_STOP_TIMER]
        ss[b, CAPPED] += cr[R_CAPPED]
        ss[b, ITERATIONS] += cr[R_ITERATIONS]
        ss[b, ACTIVE_STEPS] += 1.0
        ss[b, DURATION] = time
        # --- bookkeeping
        spinning = True
        stalled = True      # no driven wheel propels, those in stall at their motor's limit: it cannot start
        any_driven = False
        for w in range(nw):
            omega[b, w] = ch[w, C_OMEGA]
            aw[b, w, WR_ENTRY] = ch[w, C_ENTRY]
            aw[b, w, E_BATTERY] += ch[w, C_P_BATTERY] * dt
            aw[b, w, E_MOTOR] += ch[w, C_P_MOTOR] * dt
            aw[b, w, E_SLIP] += ch[w, C_P_SLIP] * dt
            aw[b, w, E_COMPACTION] += ch[w, C_P_COMPACTION] * dt
            aw[b, w, E_BULLDOZING] += ch[w, C_P_BULLDOZING] * dt
            aw[b, w, E_ROLLING] += ch[w, C_P_ROLLING] * dt
            aw[b, w, E_BRAKE] += ch[w, C_P_BRAKE] * dt
            aw[b, w, SLIP_SUM] += ch[w, C_SLIP]
            aw[b, w, OVERLOADED] += ch[w, C_OVERLOADED]
            if ch[w, C_SINKAGE] > aw[b, w, MAX_SINKAGE]:
                aw[b, w, MAX_SINKAGE] = ch[w, C_SINKAGE]
            regime = int(ch[w, C_REGIME])
            aw[b, w, REG_ROLL + regime] += 1.0
            if wp[b, w, W_STALL] > 0.0:
                any_driven = True
                aw[b, w, DRIVEN_STEPS] += 1.0
                aw[b, w, MOTOR_LIMITED] += ch[w, C_MOTOR_LIMITED]
                if regime != SPIN:
                    spinning = False
                if regime != SPIN and (regime != STALL or ch[w, C_MOTOR_LIMITED] == 0.0):
                    stalled = False
        if record and k % every == 0 and k // every < rr.shape[1]:
            row = k // every
            energy = 0.0
            for w in range(nw):
                energy += aw[b, w, E_BATTERY]
            rr[b, row, 0] = time
            rr[b, row, 1] = ss[b, X]
            rr[b, row, 2] = _interp(ss[b, X], tdist[b], telev[b], npts)
            rr[b, row, 3] = ss[b, V]
            rr[b, row, 4] = cr[R_TARGET]
            rr[b, row, 5] = cr[R_SLOPE]
            rr[b, row, 6] = energy
            for w in range(nw):
                rw[b, row, w, 0] = ch[w, C_LOAD]
                rw[b, row, w, 1] = ch[w, C_SINKAGE]
                rw[b, row, w, 2] = ch[w, C_SLIP]
                rw[b, row, w, 3] = ch[w, C_THRUST]
                rw[b, row, w, 4] = ch[w, C_RESISTANCE]
                rw[b, row, w, 5] = ch[w, C_MOTOR]
                rw[b, row, w, 6] = ch[w, C_BRAKE]
                rw[b, row, w, 7] = ch[w, C_OMEGA]
                rw[b, row, w, 8] = ch[w, C_REGIME]
        # --- events
        k += 1
        ss[b, STEP] = k
        if any_driven and spinning and abs(ss[b, V]) < rp[b, STUCK_SPEED]:
            ss[b, STUCK_FOR] += dt
        else:
            ss[b, STUCK_FOR] = 0.0
        if any_driven and stalled and not spinning and abs(ss[b, V]) < rp[b, STUCK_SPEED]:
            ss[b, STALLED_FOR] += dt
        else:
            ss[b, STALLED_FOR] = 0.0
        if ss[b, X] >= rp[b, END]:
            ss[b, TERMINATION] = TERM_COMPLETED
            ss[b, ACTIVE] = 0.0
        elif ss[b, STUCK_FOR] >= rp[b, STUCK_TIME] - 1e-9:
            ss[b, TERMINATION] = TERM_STUCK
            ss[b, STUCK_POSITION] = ss[b, X]
            ss[b, ACTIVE] = 0.0
        elif ss[b, STALLED_FOR] >= rp[b, STUCK_TIME] - 1e-9:
            ss[b, TERMINATION] = TERM_STALLED
            ss[b, ACTIVE] = 0.0
    if k >= last:
        ss[b, ACTIVE] = 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def run_serial(k_end, rp, ap, wp, tdist, telev, tslope, zstart, soil, pdist, pspeed, spos, sdur, ss, omega, aw,
               rr, rw):
    """As :func:`run_chunk`, one rover after the other: for single runs and small batches.

    Compiling the parallel loop costs several times the serial kernel's compile; a run of
    one rover has nothing to share out, so it never pays for it.
    """
    for b in range(rp.shape[0]):
        _run_rover(b, k_end, rp, ap, wp, tdist, telev, tslope, zstart, soil, pdist, pspeed, spos, sdur, ss, omega,
                   aw, rr, rw)


@njit(cache=True, parallel=True, error_model="numpy")
def run_chunk(k_end, rp, ap, wp, tdist, telev, tslope, zstart, soil, pdist, pspeed, spos, sdur, ss, omega, aw,
              rr, rw):
    """Advance every active rover up to step ``k_end`` (or its end); the batch's rovers in parallel."""
    for b in prange(rp.shape[0]):
        _run_rover(b, k_end, rp, ap, wp, tdist, telev, tslope, zstart, soil, pdist, pspeed, spos, sdur, ss, omega,
                   aw, rr, rw)


@njit(cache=True, error_model="numpy")
def step_once(b, rp, ap, wp, tdist, telev, tslope, zstart, soil, pdist, pspeed, spos, sdur, ss, omega):
    """One step of rover b without committing it: (wheel channels (W, N_CH), rover channels (N_CR,)).

    For tests: the kernel's step against the numpy reference step from the same state
    (a Wong-Reece wheel's entry angle is solved from eq. (8)'s start, not the last step's).
    """
    nw = int(rp[b, NWHEELS])
    na = int(rp[b, NAXLES])
    ch = np.zeros((nw, N_CH))
    cr = np.zeros(N_CR)
    aw = np.zeros((rp.shape[0], nw, N_AW))
    _advance(b, rp, ap, wp, tdist, telev, tslope, zstart, soil, pdist, pspeed, spos, sdur, ss, omega, aw, ch, cr,
             np.zeros(na), np.zeros(na, dtype=np.bool_), np.zeros(nw), np.zeros(nw), np.zeros(nw), np.zeros(nw),
             np.zeros(nw), np.zeros(nw), np.zeros(nw), np.zeros(nw, dtype=np.bool_),
             np.zeros((nw, N_WRF, MAX_NODES)), np.zeros((nw, N_WRP)))
    return ch, cr
