"""The reported 95 % intervals hold the true value about 95 % of the time: 100 seeded noisy repetitions.

The plate and shear fits are the fair and fast test of the intervals: the interval code
(Jacobian, covariance, Student's t) is the one every fit uses, model-independent, and these
two models are nonlinear in their parameters (n in z^n, K in exp(-j / K)) as the wheel
models are, at a few milliseconds a
fit instead of seconds.  With 100 repetitions the count of hits of a true 95 % interval is
binomial(100, 0.95): 90 to 99 holds it with probability 0.98.
"""

from __future__ import annotations

import numpy as np
from calibrate_data import PLATE, SHEAR, csv_text, plate_columns, shear_columns

from terramech import calibrate as cal

REPETITIONS = 100


def _coverage(make, fit, truth, repetitions=REPETITIONS, **options):
    hits = {k: 0 for k in truth}
    counted = {k: 0 for k in truth}
    for seed in range(repetitions):
        rng = np.random.default_rng(1000 + seed)
        c = fit(cal.read_measurements("test.csv", text=csv_text(make(rng))), workers=1, starts=1, seed=seed,
                **options)
        for name, value in truth.items():
            p = c.parameters[name]
            if p["identifiable"]:
                counted[name] += 1
                hits[name] += p["interval"][0] <= value <= p["interval"][1]
    return hits, counted


def test_shear_jacobian_intervals_cover_the_truth():
    hits, counted = _coverage(lambda rng: shear_columns(noise=150.0, rng=rng), cal.shear, SHEAR)
    for name in SHEAR:
        assert counted[name] == REPETITIONS, (name, counted)        # three stresses determine all three
        assert 90 <= hits[name] <= 99, (name, hits[name])


def test_plate_jacobian_intervals_cover_the_truth():
    # 0.3 % noise, each point's standard deviation given (std_pressure: the fit's weights): k_phi and n
    # correlate beyond 0.95 (ln z far from 0) but stay within 1 %, so all three count
    def make(rng):
        columns = plate_columns(noise=0.003, rng=rng)
        columns["std_pressure [Pa]"] = 0.003 * columns["pressure [Pa]"]
        return columns

    hits, counted = _coverage(make, cal.plate, PLATE)
    for name in PLATE:
        assert counted[name] >= 90, (name, counted)
        share = hits[name] / counted[name]
        assert 0.90 <= share <= 0.99, (name, hits[name], counted[name])
