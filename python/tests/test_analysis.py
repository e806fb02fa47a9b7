"""ripples.analysis on numpy arrays, against closed forms and numpy's own estimates."""
import math

import numpy as np
import pytest

from ripples import analysis


def test_mean_with_error_is_the_mean_and_sd_over_sqrt_n():
    v = np.array([1.0, 2.0, 4.0, 7.0])
    r = analysis.mean_with_error(v)
    assert r["mean"] == pytest.approx(3.5, rel=1e-15)
    assert r["error"] == pytest.approx(np.std(v, ddof=1) / 2, rel=1e-14)
    assert r["n"] == 4
    assert math.isinf(analysis.mean_with_error([5.0])["error"])  # one value says nothing about the spread


def test_blocked_error_of_independent_values_is_the_naive_error():
    # 2^14 independent normal values: every blocking level estimates sd/sqrt(n); the largest over
    # the levels kept (>= 16 blocks) is within a few of its own relative errors, sqrt(2/(16-1)) = 0.37
    # at the coarsest; the test allows a factor 2.
    rng = np.random.default_rng(7)
    x = rng.normal(size=2 ** 14)
    r = analysis.blocked_mean(x)
    naive = np.std(x, ddof=1) / math.sqrt(x.size)
    assert r["naive_error"] == pytest.approx(naive, rel=1e-12)
    assert naive <= r["error"] < 2 * naive
    assert r["mean"] == pytest.approx(x.mean(), rel=1e-12)


def test_blocked_error_sees_correlation():
    # An AR(1) series with phi = 0.9: the error of its mean is sqrt((1+phi)/(1-phi)) = 4.36 times
    # the naive one; blocking finds most of it (the plateau within 30 %).
    rng = np.random.default_rng(3)
    n, phi = 2 ** 16, 0.9
    e = rng.normal(size=n)
    x = np.empty(n)
    x[0] = e[0]
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    r = analysis.blocked_mean(x)
    ratio = r["error"] / r["naive_error"]
    assert 0.7 * math.sqrt((1 + phi) / (1 - phi)) < ratio < 1.3 * math.sqrt((1 + phi) / (1 - phi))
    # tau = (1 + phi) / (1 - phi) = 19 samples; the estimate, truncated at the first negative
    # autocorrelation, within 30 %.
    assert analysis.correlation_time(x) == pytest.approx(19, rel=0.3)


def test_steady_state_finds_the_end_of_a_transient():
    rng = np.random.default_rng(1)
    x = np.concatenate([np.linspace(10, 1, 200), np.ones(1800)]) + 0.1 * rng.normal(size=2000)
    r = analysis.steady_state(x)
    assert r["steady"] and 150 <= r["start"] <= 260


def test_drift_test_tells_a_trend_from_noise():
    rng = np.random.default_rng(5)
    noise = rng.normal(size=1200)
    assert analysis.drift_test(noise + np.linspace(0, 3, 1200))["drifting"]
    r = analysis.drift_test(noise)
    assert r["tested"] and not r["drifting"]


def test_fit_line_recovers_an_exact_line():
    x = np.linspace(0, 5, 11)
    f = analysis.fit_line(x, 2.5 - 0.75 * x)
    assert f["intercept"] == pytest.approx(2.5, abs=1e-12) and f["slope"] == pytest.approx(-0.75, abs=1e-12)
    assert f["chi2"] == pytest.approx(0, abs=1e-20) and f["n"] == 11
    w = analysis.fit_line(x, 1 + x, sigma=np.full(11, 0.1))
    assert w["slope"] == pytest.approx(1, abs=1e-12)


def test_fit_threshold_recovers_u_th_of_exact_data():
    u = np.array([3.0, 4.0, 5.0, 6.0])
    q = 0.8 * (u - 1.7) ** 2
    f = analysis.fit_threshold(u, q, 0.01 * q)
    assert f["u_threshold"][0] == pytest.approx(1.7, rel=1e-9)
    assert f["prefactor"][0] == pytest.approx(0.8, rel=1e-9)
    assert all(p["used"] for p in f["points"])


def test_fit_threshold_refuses_too_few_points():
    with pytest.raises(ValueError, match="usable point"):
        analysis.fit_threshold([3.0, 4.0], [0.0, 1e-5], [0.1, 0.1])


def test_fit_dispersion_recovers_a_and_b_of_exact_data():
    # sigma = a phi_b k - b q_s k^2 with a = 2, phi_b = 0.05, b = 0.5, q_s = 0.3: the maximum at
    # k* = a phi_b / (2 b q_s) = 1/3.
    k = np.linspace(0.05, 0.6, 8)
    sigma = 2 * 0.05 * k - 0.5 * 0.3 * k ** 2
    f = analysis.fit_dispersion(k, sigma, np.full(8, 1e-4), (0.05, 1e-6), {"mean": 0.3, "error": 1e-6})
    assert f["a"]["mean"] == pytest.approx(2, rel=1e-6) and f["b"]["mean"] == pytest.approx(0.5, rel=1e-6)
    assert f["has_maximum"] and f["k_max"]["mean"] == pytest.approx(1 / 3, rel=1e-6)
    assert f["lambda_max"]["mean"] == pytest.approx(2 * math.pi * 3, rel=1e-6)
    g = analysis.fit_k2_k4(k, 3 * k ** 2 - 4 * k ** 4, np.full(8, 1e-4))
    assert g["A"]["mean"] == pytest.approx(3, rel=1e-6) and g["B"]["mean"] == pytest.approx(4, rel=1e-6)


@pytest.mark.parametrize("call, words", [
    (lambda: analysis.mean_with_error(np.ones((3, 3))), "1-D"),
    (lambda: analysis.fit_line([1.0, 2.0], [1.0]), "as many values"),
    (lambda: analysis.fit_threshold([1.0, 2.0], [1.0], [1.0]), "one value each"),
    (lambda: analysis.fit_dispersion([0.1, 0.2], [1.0, 2.0], [1.0], (0.1, 0), (1, 0)), "one each per point"),
    (lambda: analysis.steady_state([1.0, 2.0]), "at least"),
])
def test_bad_arrays_raise_value_error(call, words):
    with pytest.raises(ValueError, match=words):
        call()
