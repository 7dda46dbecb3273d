"""The batched compiled wheel law (``terramech.kernel.wheel_law``) against the library's models.

The law a host calls with per-wheel state arrays is the planar kernel's own compiled
code; here it is held to the vectorised models on random wheels, soils and states:
the white paper's ``evaluate_forces`` and eq. (23)/(26)'s bracket, and
``WongReeceResistance.evaluate`` (both laws mixed in one call).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import terramech as tm
from terramech import formulas as f
from terramech import kernel as k
from terramech.resistance import evaluate_forces
from terramech.sim.dynamics import regularised_slip
from terramech.sim.terrain import SOIL_FIELDS
from terramech.wong_reece import WongReeceResistance


def soil_row(soil):
    values = [getattr(soil, name) for name in SOIL_FIELDS]
    phi = soil.friction_angle
    return values + [math.tan(phi), math.tan(0.25 * math.pi - 0.5 * phi), math.tan(0.25 * math.pi + 0.5 * phi)]


def random_wheels(rng, size):
    cases = []
    for _ in range(size):
        soil = tm.SoilParameter(k_c=rng.uniform(0, 5e3), k_phi=rng.uniform(5e4, 1.5e6), n=rng.uniform(0.6, 1.4),
                                cohesion=rng.uniform(0, 3e3), friction_angle=rng.uniform(0.35, 0.8),
                                unit_weight=rng.uniform(1e3, 3e4), shear_modulus=rng.uniform(0.005, 0.05))
        grousers = rng.random() < 0.5
        wheel = tm.WheelParameter(diameter=rng.uniform(0.3, 1.2), width=rng.uniform(0.08, 0.4),
                                  rolling_coefficient=rng.uniform(0.0, 0.1),
                                  grouser_count=int(rng.integers(6, 30)) if grousers else 0,
                                  grouser_height=rng.uniform(0.002, 0.03) if grousers else 0.0)
        options = dict(a0=rng.uniform(0.3, 0.5), a1=rng.uniform(-0.2, 0.2), rear_angle=-rng.uniform(0, 0.2),
                       sinkage_exponent_slope=rng.uniform(0, 0.3) * (rng.random() < 0.5),
                       lyasko=bool(rng.random() < 0.5), grouser_factor=rng.uniform(0.2, 1.0))
        cases.append((soil, wheel, options, bool(rng.random() < 0.5), bool(rng.random() < 0.5)))
    return cases


def pack_rows(cases):
    n = len(cases)
    wheel = np.zeros((n, k.N_WP))
    soil = np.zeros((n, k.N_SOIL))
    options = np.zeros((n, k.N_O))
    model = np.zeros(n, dtype=np.int64)
    for i, (s, w, o, wong, bulldoze) in enumerate(cases):
        wheel[i, [k.W_DIAMETER, k.W_WIDTH, k.W_ROLLING, k.W_GROUSERS, k.W_GROUSER_HEIGHT]] = (
            w.diameter, w.width, w.rolling_coefficient, w.grouser_count, w.grouser_height)
        soil[i] = soil_row(s)
        options[i] = (o["a0"], o["a1"], o["rear_angle"], o["sinkage_exponent_slope"], float(o["lyasko"]),
                      o["grouser_factor"], float(bulldoze))
        model[i] = k.MODEL_WONG_REECE if wong else k.MODEL_WHITE_PAPER
    return model, wheel, soil, options


def test_one_call_evaluates_both_laws_as_the_library_does():
    rng = np.random.default_rng(16)
    cases = random_wheels(rng, 400)
    model, wheel, soil, options = pack_rows(cases)
    n = len(cases)
    load = rng.uniform(20.0, 2500.0, n)
    velocity = rng.uniform(-2.0, 2.0, n)
    omega = velocity / (0.5 * wheel[:, k.W_DIAMETER]) * rng.uniform(0.0, 2.0, n)
    out = np.zeros((n, k.N_OUT))
    k.wheel_law(model, load, velocity, omega, wheel, soil, options, 0.01, out)
    slip = regularised_slip(velocity, omega * 0.5 * wheel[:, k.W_DIAMETER], 0.01, partials=False)
    worst = {"white-paper": 0.0, "wong-reece": 0.0}
    for i, (s, w, o, wong, bulldoze) in enumerate(cases):
        assert out[i, k.OUT_SLIP] == slip[i]       # the same definition, the same arithmetic
        if wong:
            mirror = -1.0 if velocity[i] < 0.0 else 1.0
            fw = WongReeceResistance(tm.WheelSoilContact(s, w), **o).evaluate(load[i], slip=mirror * slip[i])
            expected = {k.OUT_SINKAGE: fw.sinkage, k.OUT_TRACTIVE: mirror * fw.tractive_force,
                        k.OUT_TORQUE: mirror * fw.driving_torque, k.OUT_ENTRY: fw.entry_angle,
                        k.OUT_LENGTH: fw.contact_length,
                        k.OUT_RESISTANCE: fw.total_resistance + load[i] * w.rolling_coefficient}
        else:
            ns = type("Soil", (), {name: getattr(s, name) for name in SOIL_FIELDS})
            nw = type("Wheel", (), {"diameter": w.diameter, "width": w.width, "rolling_coefficient":
                                    w.rolling_coefficient, "grouser_count": w.grouser_count,
                                    "grouser_height": w.grouser_height, "has_grousers": w.grouser_height > 0.0})
            fp = evaluate_forces(ns, nw, np.array([load[i]]), 1.0, np.array([bulldoze]), False)
            thrust = fp.ideal_tractive_force[0] * f.shear_displacement_factor(slip[i], fp.contact_length[0],
                                                                             s.shear_modulus)
            expected = {k.OUT_SINKAGE: fp.sinkage[0], k.OUT_TRACTIVE: thrust, k.OUT_TORQUE: 0.5 * w.diameter * thrust,
                        k.OUT_RESISTANCE: fp.total_resistance[0], k.OUT_MAX_TRACTIVE: fp.max_tractive_force[0],
                        k.OUT_LENGTH: fp.contact_length[0], k.OUT_ENTRY: fp.contact_angle[0]}
        for column, value in expected.items():
            error = abs(out[i, column] - value) / max(abs(float(value)), 1e-3)
            worst["wong-reece" if wong else "white-paper"] = max(worst["wong-reece" if wong else "white-paper"],
                                                                 error)
    # the white paper: the same expressions in the same order, libm against numpy (test_kernel's 1e-12); Wong-Reece:
    # the transcription's 1e-11 (test_kernel_wong_reece)
    assert worst["white-paper"] < 1e-12 and worst["wong-reece"] < 1e-10
    assert model.sum() > 100 and (model == 0).sum() > 100      # both laws in the call


@pytest.mark.parametrize("wong", [False, True])
def test_the_load_from_a_sinkage_gives_that_sinkage_back(wong):
    # load_from_sinkage is the inverse of the law's sinkage: the law at that load sinks the wheel to it
    rng = np.random.default_rng(17 + wong)
    cases = [(s, w, o, wong, False) for s, w, o, _wong, _b in random_wheels(rng, 100)]
    model, wheel, soil, options = pack_rows(cases)
    sinkage = rng.uniform(0.002, 0.05, len(cases))
    slip = rng.uniform(0.0, 0.6, len(cases))
    load = np.zeros(len(cases))
    k.load_from_sinkage(model, sinkage, slip, wheel, soil, options, load)
    velocity = np.ones(len(cases))
    omega = velocity / ((1.0 - slip) * 0.5 * wheel[:, k.W_DIAMETER])     # driving: s = 1 - V / (omega r)
    out = np.zeros((len(cases), k.N_OUT))
    k.wheel_law(model, load, velocity, omega, wheel, soil, options, 0.01, out)
    assert np.allclose(out[:, k.OUT_SLIP], slip, rtol=1e-12)
    # the law's own root solve stops within 1e-13 of the load; dW/dz / W ~ (2n + 1) / (2 z): 1e-11 in z
    assert np.allclose(out[:, k.OUT_SINKAGE], sinkage, rtol=1e-10, atol=0.0)
