"""Decimation for display: a min/max envelope that keeps every spike a screen could show.

A 100-s run at 1 kHz has 100,001 samples; a figure is a few thousand pixels wide.
:func:`envelope` cuts a series into buckets of consecutive samples and keeps, of each,
its smallest and its largest sample in time order, so the drawn line covers the same
vertical extent in every pixel column as the full series: chatter stays a solid band
and a one-sample spike stays visible.
"""

from __future__ import annotations

import numpy as np

#: Buckets per figure axis: about two per pixel column of a 9-inch figure at 100 dpi.
DISPLAY_BUCKETS = 2000


def envelope(t: np.ndarray, y: np.ndarray, max_points: int = DISPLAY_BUCKETS):
    """Thin ``(t, y)`` to about ``2 * max_points`` points keeping each bucket's min and max.

    Returns the input unchanged when it is already short enough.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    n = t.size
    if n <= 2 * max_points:
        return t, y
    size = int(np.ceil(n / max_points))
    m = n // size
    tb = t[: m * size].reshape(m, size)
    yb = y[: m * size].reshape(m, size)
    with np.errstate(invalid="ignore"):
        i_min = np.nanargmin(np.where(np.isfinite(yb), yb, np.inf), axis=1)
        i_max = np.nanargmax(np.where(np.isfinite(yb), yb, -np.inf), axis=1)
    first = np.minimum(i_min, i_max)
    second = np.maximum(i_min, i_max)
    rows = np.arange(m)
    t_out = np.column_stack([tb[rows, first], tb[rows, second]]).ravel()
    y_out = np.column_stack([yb[rows, first], yb[rows, second]]).ravel()
    if m * size < n:
        t_out = np.r_[t_out, t[m * size:]]
        y_out = np.r_[y_out, y[m * size:]]
    return t_out, y_out


def plot_series(ax, t, y, **kw):
    """``ax.plot(t, y, **kw)`` of the series' :func:`envelope`."""
    return ax.plot(*envelope(t, y), **kw)
