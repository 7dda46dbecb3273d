"""Random soil fields: the statistics asked of them over 200 seeded realisations, and their reproducibility."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.special import ndtri

from terramech.fields import circulant_embedding, correlate, field_rng, gaussian_field, marginal, standard_fields

ELL = 30.0     # m
DX = 5.0       # m
SHAPE = (64, 128)
REALISATIONS = 200


@pytest.fixture(scope="module")
def fields():
    return np.array([gaussian_field(SHAPE, DX, length=ELL, seed=s) for s in range(REALISATIONS)])


def _lag_correlation(f, cells):
    a, b = f[:, :, :-cells].ravel(), f[:, :, cells:].ravel()
    return float(np.corrcoef(a, b)[0, 1])


def test_pointwise_variance_within_5_percent(fields):
    # mean over the grid of each point's variance across the 200 realisations; target 1
    assert abs(fields.var(axis=0).mean() - 1.0) < 0.05   # the issue's +-5 %


@pytest.mark.parametrize("lag", [ELL / 2, ELL, 2 * ELL])
def test_correlation_at_half_one_and_two_lengths(fields, lag):
    import gstools

    # the target from gstools' exponential model (an independent implementation): exp(-lag / l)
    # = 0.6065, 0.3679, 0.1353
    target = float(gstools.Exponential(dim=2, var=1.0, len_scale=ELL).correlation(lag))
    assert_allclose(target, math.exp(-lag / ELL), rtol=1e-12)   # the same definition of the length
    assert abs(_lag_correlation(fields, round(lag / DX)) - target) < 0.03   # the issue's +-0.03


def test_the_same_seed_gives_the_same_field_and_keys_are_independent():
    a = gaussian_field(SHAPE, DX, length=ELL, seed=7)
    assert np.array_equal(a, gaussian_field(SHAPE, DX, length=ELL, seed=7))
    e = circulant_embedding(SHAPE, DX, ELL)
    f1 = standard_fields(e, 1, field_rng(3, 17, 2, 0))[0]
    f2 = standard_fields(e, 1, field_rng(3, 17, 2, 0))[0]
    f3 = standard_fields(e, 1, field_rng(3, 18, 2, 0))[0]
    assert np.array_equal(f1, f2)
    assert abs(np.corrcoef(f1.ravel(), f3.ravel())[0, 1]) < 0.2   # independent draws of 8192 correlated points


def test_lognormal_marginal_median_and_cov(fields):
    # median 200 Pa, cov 0.5: sigma = sqrt(ln(1.25)) = 0.472381
    values = marginal(fields, "lognormal", 200.0, cov=0.5)
    assert abs(np.median(values) / 200.0 - 1.0) < 0.03        # the issue's +-3 %
    assert abs(values.std() / values.mean() / 0.5 - 1.0) < 0.05  # the issue's +-5 %


def test_truncated_normal_and_uniform_marginals():
    z = np.linspace(-6, 6, 20001)
    t = marginal(z, "truncnorm", 0.6, sd=0.2, low=0.4, high=0.9)
    assert t.min() >= 0.4 and t.max() <= 0.9
    # the median of a normal truncated at -1 sd and +1.5 sd is 0.6 + 0.2 * ndtri((ndtr(-1) + ndtr(1.5)) / 2)
    # = 0.6 + 0.2 * ndtri((0.158655 + 0.933193) / 2) = 0.6 + 0.2 * ndtri(0.545924) = 0.6 + 0.2 * 0.115370
    # = 0.623074 (scipy.stats.truncnorm(-1, 1.5, loc=0.6, scale=0.2).median() agrees)
    assert_allclose(marginal(0.0, "truncnorm", 0.6, sd=0.2, low=0.4, high=0.9), 0.623074, atol=1e-6)  # 6 digits
    from scipy.stats import truncnorm

    q = np.array([0.1, 0.5, 0.9])
    assert_allclose(marginal(ndtri(q), "truncnorm", 0.6, sd=0.2, low=0.4, high=0.9),
                    truncnorm(-1.0, 1.5, loc=0.6, scale=0.2).ppf(q), rtol=1e-10)  # two paths to one quantile
    # uniform about 10 with sd 1: half-width sqrt(3); z = 0 is the midpoint
    assert_allclose(marginal(np.array([-40.0, 0.0, 40.0]), "uniform", 10.0, sd=1.0),
                    [10 - math.sqrt(3), 10.0, 10 + math.sqrt(3)], atol=1e-12)


def test_imposed_cross_correlation(fields):
    a = fields[:100]
    b = fields[100:]
    mixed = correlate(np.stack([a, b]), [[1.0, -0.4], [-0.4, 1.0]])
    assert abs(np.corrcoef(mixed[0].ravel(), mixed[1].ravel())[0, 1] + 0.4) < 0.05   # the issue's +-0.05
    assert abs(mixed[1].var() - 1.0) < 0.05   # each keeps unit variance


def test_negative_eigenvalues_are_reported_not_clipped_silently():
    # the Gaussian model is smooth: its embedding has eigenvalues negative by rounding, reported
    e = circulant_embedding((40, 40), 1.0, 8.0, "gaussian")
    assert 0.0 <= e.negative_fraction <= 1e-10
    assert np.isfinite(e.min_eigenvalue)
    exponential = circulant_embedding((40, 40), 1.0, 8.0, "exponential")
    assert exponential.negative_fraction <= 1e-10
