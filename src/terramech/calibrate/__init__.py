"""Soil parameters from measurements: plate-sinkage, shear and single-wheel tests, with their uncertainty.

* :func:`plate`: pressure–sinkage curves of two plate sizes or more -> k_c, k_phi, n (eq. 6);
* :func:`shear`: shear stress–displacement curves -> c, phi (Mohr–Coulomb) and K (Janosi–Hanamoto);
* :func:`wheel`: single-wheel runs -> any subset of either wheel model's parameters.

Each returns a :class:`Calibration`: the fitted values with standard errors, covariance,
correlation and 95 % intervals, which of them the data cannot determine, the RMSE and
R^2 per measured quantity, ``predict(...)`` and ``to_soil()``.  Measurement files are CSV
with units in the header (:func:`read_measurements`).  The method is in
:mod:`terramech.calibrate.engine`; :func:`posterior` samples the Bayesian posterior
(``pip install "terramech[bayes]"``).
"""

from .fit_plate import plate
from .fit_shear import shear
from .fit_wheel import wheel
from .measurements import MeasurementError, Measurements, bundled, read_measurements
from .posterior import posterior
from .result import Calibration

__all__ = ["Calibration", "MeasurementError", "Measurements", "bundled", "plate", "posterior", "read_measurements",
           "shear", "wheel"]
