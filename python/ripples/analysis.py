"""The analysis functions of ripples on numpy arrays: the code `ripples run` and the studies use.

  mean_with_error(values)              mean of independent values, standard error sd/sqrt(n)
  blocked_mean(series, min_blocks=16)  mean of a correlated series, error by repeated blocking
  correlation_time(series)             integrated autocorrelation time [samples]
  steady_state(series, batch=5)        where the steady part starts (MSER): {'start', 'steady'}
  drift_test(series)                   trend and von Neumann tests of a series that should be steady
  fit_line(x, y, sigma=None)           least-squares straight line
  fit_threshold(u_star, q_s, q_s_error)   q_s = A (u_* - u_th)^2 (`ripples threshold`)
  fit_dispersion(k, sigma, sigma_error, erosion_rate, q_s)   sigma = a phi_b k - b q_s k^2
  fit_k2_k4(k, sigma, sigma_error)     sigma = A k^2 - B k^4

Means with errors come back as {'mean', 'error', 'n'}; fits as dicts (docs/python.md). Bad input
(a 2-D array, too few values, arrays of different lengths) raises ValueError."""
from ._ripples import (blocked_mean, correlation_time, drift_test, fit_dispersion, fit_k2_k4, fit_line,
                       fit_threshold, mean_with_error)
from ._ripples import steady_state

__all__ = ["mean_with_error", "blocked_mean", "correlation_time", "steady_state", "drift_test", "fit_line",
           "fit_threshold", "fit_dispersion", "fit_k2_k4"]
