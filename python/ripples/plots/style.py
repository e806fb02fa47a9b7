"""The look of every ripples figure: one set of colours and colour maps, and new figures made
without pyplot (a matplotlib Figure of its own, drawn with the Agg renderer when saved: no display,
no global state, nothing to close)."""
from matplotlib.figure import Figure

# The colours of every figure: matplotlib's default cycle by name, and a grey (reptation GREEN,
# saltation ORANGE, the bed GREY wherever they appear).
BLUE = "#1f77b4"
ORANGE = "#ff7f0e"
GREEN = "#2ca02c"
RED = "#d62728"
PURPLE = "#9467bd"
BROWN = "#8c564b"
GREY = "0.45"
# One colour a wind (or a folder), in this order, in every figure that draws several.
WIND_COLOURS = [RED, GREEN, BLUE, PURPLE, ORANGE]
# Colour maps: the wind speed, the grains' speed, the bed elevation (signed, centred on 0).
WIND_MAP, GRAIN_MAP, BED_MAP = "Blues", "YlOrBr", "RdBu_r"


def subplots(nrows=1, ncols=1, *, figsize=None, **kw):
    """A new Figure (not registered with pyplot) and its axes, as pyplot.subplots returns them."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(nrows, ncols, **kw)


def layout(fig, w_pad=None):
    """Lays the figure out (tight_layout, with w_pad if given); returns it."""
    if w_pad is None:
        fig.tight_layout()
    else:
        fig.tight_layout(w_pad=w_pad)
    return fig
