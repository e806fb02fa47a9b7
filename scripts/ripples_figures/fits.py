"""The weighted straight line of every figure, now ripples.plots.fits: kept under this name for the
scripts that import it from here."""
import ripples_figures  # noqa: F401 (makes ripples importable)
from ripples.plots.fits import Line, weighted_line  # noqa: F401
