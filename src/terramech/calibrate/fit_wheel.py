"""Single-wheel rig runs -> any subset of the parameters of either wheel model.

Each row is one steady run: its slip and normal load, and what was measured of drawbar
pull, driving torque and sinkage.  The wheel's predictions come from
:func:`terramech.models.wheel_response`, the function every command uses: the white
paper's closed form (eqs. 7–27; a run at negative slip takes the braked rolling
coefficient of eq. 15) or the Wong–Reece stress integrals, evaluated for all runs in one
vectorised call.  Both models are planar: a run at a slip angle other than zero cannot
be fitted, and a lateral force is listed as ignored.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..models import MODEL_NAMES, WONG_REECE_OPTIONS, WheelModel, wheel_response
from .common import as_measurements, ignored_columns
from .measurements import MeasurementError
from .parameters import MODEL_NAMES as MODEL_PARAMETERS
from .parameters import SOIL_NAMES, WHEEL_NAMES
from .workflow import calibrate, check_free

__all__ = ["wheel", "WheelPredictor", "WHEEL_QUANTITIES"]

WHEEL_QUANTITIES = ("drawbar_pull", "driving_torque", "sinkage")
_WHEEL_FIELDS = ("diameter", "width", "rolling_coefficient", "braked_rolling_coefficient", "grouser_count",
                 "grouser_height")


class WheelPredictor:
    """The chosen model's drawbar pull, driving torque and sinkage at each run's load and slip (picklable)."""

    def __init__(self, model: str, wheel: dict, switches: dict):
        self.model = model
        self.wheel = dict(wheel)
        self.switches = dict(switches)      # lyasko, bulldozing: true/false options, never fitted

    def __call__(self, values, inputs):
        from ..soil import SoilParameter
        from ..wheel import WheelParameter

        soil = SoilParameter(**{k: values.get(k) for k in SOIL_NAMES})
        wheel = WheelParameter(**{**self.wheel, **{k: values[k] for k in WHEEL_NAMES if k in values}})
        options = {k: values[k] for k in WONG_REECE_OPTIONS if k in values and k in MODEL_PARAMETERS}
        if self.model == "wong-reece":
            model = WheelModel(wheel="wong-reece", lyasko=self.switches.get("lyasko", False), **options)
        else:
            model = WheelModel(bulldozing=self.switches.get("bulldozing", True))
        slip = inputs["slip"]
        response = wheel_response(model, soil, wheel, inputs["normal_load"], slip,
                                  braked=np.asarray(slip) < 0.0 if self.model != "wong-reece" else False)
        return {q: np.asarray(getattr(response, q), dtype=float) for q in WHEEL_QUANTITIES}


def _soil(soil):
    from ..soil import SoilParameter

    if isinstance(soil, SoilParameter):
        return soil
    return SoilParameter.from_preset(str(soil))


def wheel(data, *, model="white-paper", free, soil="lunar-white-paper", wheel, options=None, quantities=None,
          bounds=None, loss="linear", starts=8, seed=0, workers=None, bootstrap=0, holdout=None, holdout_starts=None):
    """Fit chosen parameters of a wheel model to single-wheel runs.

    Parameters
    ----------
    data : str, Path or Measurements
        Columns ``slip`` and ``normal_load``, and one or more of ``drawbar_pull``,
        ``driving_torque``, ``sinkage`` (with ``std_NAME`` to weigh them).  A
        ``slip_angle`` column must be 0 in every row (select those rows first:
        ``Measurements.select("slip_angle", "0 deg")``).
    model : {"white-paper", "wong-reece"}
    free : sequence of str or str
        Parameters to fit: soil fields (``n``, ``k_c``, ``k_phi``, ``cohesion``,
        ``friction_angle``, ``unit_weight``, ``shear_modulus``), Wong–Reece options (``a0``,
        ``a1``, ``rear_angle``, ``sinkage_exponent_slope``, ``grouser_factor``) or the
        white paper's ``rolling_coefficient`` and ``braked_rolling_coefficient``.
    soil : str or SoilParameter
        The preset (or soil) the other soil values come from.
    wheel : WheelParameter or dict
        The rig's wheel (``diameter``, ``width``, grousers, rolling coefficients). [SI]
    options : dict, optional
        The model's other options: Wong–Reece's ``a0``, ``a1``, ``rear_angle``,
        ``sinkage_exponent_slope``, ``lyasko``, ``grouser_factor``; the white paper's
        ``bulldozing`` (default on: a rig's wheel leads).
    quantities : sequence of str, optional
        The measured quantities to fit (default: each of drawbar_pull, driving_torque,
        sinkage the file has).
    bounds, loss, starts, seed, workers, bootstrap, holdout
        As for :func:`terramech.calibrate.plate`; a bootstrap resamples the runs.
    holdout_starts : int, optional
        Starts of each held-out fit (default: ``starts``; 1: from the given values only).

    Returns
    -------
    Calibration
    """
    from ..wheel import WheelParameter

    if model not in MODEL_NAMES:
        raise ParameterError(f"model {model!r} is not a wheel model; allowed: {', '.join(MODEL_NAMES)}",
                             field="model", value=model)
    m = as_measurements(data)
    m.require(("slip", "normal_load"), "a wheel fit")
    if m.has("slip_angle") and np.any(m.columns["slip_angle"] != 0.0):
        line = int(m.lines[np.flatnonzero(m.columns["slip_angle"] != 0.0)[0]])
        raise MeasurementError(
            f"{m.path}: line {line}, column 'slip_angle': both wheel models are planar and fit runs at slip angle 0 "
            "only; select those rows (terramech calibrate wheel --select \"slip_angle=0 deg\")", field="slip_angle")
    present = [q for q in WHEEL_QUANTITIES if m.has(q)]
    quantities = tuple(quantities) if quantities is not None else tuple(present)
    if not quantities:
        raise MeasurementError(f"{m.path}: line 1: no measured quantity to fit; the file needs one of "
                               f"{', '.join(f'{q} [..]' for q in WHEEL_QUANTITIES)} (columns: {', '.join(m.header)})",
                               field="drawbar_pull")
    for q in quantities:
        if q not in WHEEL_QUANTITIES:
            raise ParameterError(f"quantity '{q}' cannot be fitted; the models predict {', '.join(WHEEL_QUANTITIES)}",
                                 field="quantities", value=q)
        m.require((q,), "the fit of this quantity")
    options = dict(options or {})
    allowed = SOIL_NAMES + (MODEL_PARAMETERS if model == "wong-reece" else WHEEL_NAMES)
    free = check_free(free, allowed, "wheel")
    base = _soil(soil)
    wheel_values = wheel.as_dict() if isinstance(wheel, WheelParameter) else dict(wheel)
    WheelParameter(**wheel_values)                    # checked once, with the library's own messages
    fixed = {k: getattr(base, k) for k in SOIL_NAMES if k not in free and getattr(base, k) is not None}
    switches = {}
    if model == "wong-reece":
        defaults = WheelModel(wheel="wong-reece")
        known = set(WONG_REECE_OPTIONS)
        for key in options:
            if key not in known:
                raise ParameterError(f"option '{key}' is not a Wong-Reece option; allowed: "
                                     f"{', '.join(WONG_REECE_OPTIONS)}", field=key, value=key)
        for key in MODEL_PARAMETERS:
            if key not in free:
                fixed[key] = float(options.get(key, getattr(defaults, key)))
        switches["lyasko"] = bool(options.get("lyasko", False))
    else:
        for key in options:
            if key != "bulldozing":
                raise ParameterError(f"option '{key}' is not an option of the white paper's model (it takes "
                                     "bulldozing); add model='wong-reece'", field=key, value=key)
        switches["bulldozing"] = bool(options.get("bulldozing", True))
        for key in WHEEL_NAMES:
            if key not in free:
                fixed[key] = float(wheel_values.get(key) if wheel_values.get(key) is not None
                                   else wheel_values.get("rolling_coefficient", 0.0))
    needed = ["shear_modulus"] + (["unit_weight"] if model == "white-paper" else [])
    for key in needed:
        if key not in free and key not in fixed:
            raise ParameterError(f"soil {base.name!r} has no {key}, which the {model} model needs; free it or "
                                 f"give it (--{key.replace('_', '-')})", field=key)
    start = {**{k: getattr(base, k) for k in SOIL_NAMES}, **fixed}
    defaults = WheelModel(wheel="wong-reece")
    for key in MODEL_PARAMETERS:
        start.setdefault(key, float(options.get(key, getattr(defaults, key))))
    for key in WHEEL_NAMES:
        start.setdefault(key, float(wheel_values.get(key) or 0.0))
    geometry = {k: v for k, v in wheel_values.items() if k in _WHEEL_FIELDS and k not in WHEEL_NAMES}
    used = {"slip", "normal_load", *quantities, *(f"std_{q}" for q in quantities)}
    if m.has("slip_angle"):
        used.add("slip_angle")
    reasons = {"lateral_force": "neither wheel model predicts a lateral force (both are planar)"}
    for q in WHEEL_QUANTITIES:
        if q in present and q not in quantities:
            reasons[q] = "not among the fitted quantities"
    if holdout is not None:
        reasons[holdout] = "used to group the runs held out in turn"
    notes = [] if model == "wong-reece" else ["the white paper's sinkage is eq. (8)'s static sinkage: the same at "
                                               "every slip"]
    return calibrate(kind="wheel", model=model, predictor=WheelPredictor(model, geometry, switches), measurements=m,
                     free=free, fixed={**fixed, **{k: v for k, v in geometry.items() if k in WHEEL_NAMES}},
                     inputs=("normal_load", "slip"), quantities=quantities, bounds=bounds,
                     start=[start[k] for k in free], loss=loss, starts=starts, seed=seed, workers=workers,
                     bootstrap=bootstrap, holdout=holdout, holdout_starts=holdout_starts, base_soil=base,
                     ignored=ignored_columns(m, used, reasons),
                     notes=notes, options={"loss": loss, "starts": starts, "seed": seed, "bootstrap": bootstrap,
                                           "wheel": wheel_values, **switches, "soil": base.name})
