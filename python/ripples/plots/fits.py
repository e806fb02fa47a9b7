"""Weighted least squares with numpy: the straight-line fits of every figure script."""
from collections import namedtuple

import numpy as np

# y = intercept + slope x. cov: the 2 x 2 covariance of (intercept, slope) from the errors as
# given (not scaled by chi2); a line through zero has intercept 0 and only cov[1, 1] nonzero.
# errors: (error of the intercept, error of the slope). dof: points used less parameters fitted.
Line = namedtuple("Line", "intercept slope cov chi2 dof errors")


def weighted_line(x, y, sigma, through_zero=False):
    """The straight line y = a + b x (y = b x through_zero) by least squares with weights 1/sigma^2,
    over the points whose x, y and sigma are finite and sigma > 0. A Line, or None when fewer
    points are left than the line has parameters (or they do not fix it: all at one x, or at x = 0
    through zero)."""
    x, y, sigma = (np.asarray(v, float) for v in (x, y, sigma))
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(sigma) & (sigma > 0)
    x, y, w = x[ok], y[ok], 1 / sigma[ok] ** 2
    if through_zero:
        if len(x) < 1:
            return None
        sxx = np.sum(w * x * x)
        if sxx == 0:
            return None
        b = np.sum(w * x * y) / sxx
        cov = np.array([[0, 0], [0, 1 / sxx]])
        return Line(0.0, b, cov, float(np.sum(w * (y - b * x) ** 2)), len(x) - 1, (0.0, 1 / np.sqrt(sxx)))
    if len(np.unique(x)) < 2:
        return None
    A = np.vstack([np.ones_like(x), x]).T
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    a, b = cov @ (A.T @ (w * y))
    return Line(a, b, cov, float(np.sum(w * (y - a - b * x) ** 2)), len(x) - 2,
                (np.sqrt(cov[0, 0]), np.sqrt(cov[1, 1])))
