"""Figures kept for re-use within a process, one set per layout.

Most of the time matplotlib takes to draw a bench figure goes to objects that are
the same from one figure of a layout to the next: the axes, their tick marks,
labels and grid lines (~1 ms a tick), the renderer and its text and mathtext
caches.  A worker of ``bench reproduce`` draws some twenty-five figures in a
handful of layouts, so a figure that has been saved is wiped and handed out again
for the next figure of its layout instead of being built anew: about a quarter
less time per figure.

A wiped figure is the figure :func:`take` would build: its artists, legends,
titles, axis labels, colour cycle, limits and subplot parameters are reset, and it renders the
same pixels (``tests/test_figure_pool.py`` draws every bench figure after every
other).  Figures are plain :class:`matplotlib.figure.Figure` objects on an Agg
canvas, outside pyplot's registry, so nothing has to be closed.
"""

from __future__ import annotations

import weakref

import matplotlib as mpl
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

#: free figures kept per layout (a figure is drawn and saved before the next is taken)
FREE_PER_LAYOUT = 1

_SUBPLOT_PARAMS = ("left", "right", "bottom", "top", "wspace", "hspace")

#: Titles sit at the top of their axes, where auto-positioning would put them too (no
#: tick labels are drawn above an axes), without its search of every axes' ticks at draw.
_FIXED_TITLE = {"axes.titley": 1.0}

_free: dict[tuple, list[tuple[Figure, list]]] = {}
_layout_of: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()   # figure handed out -> layout


def take(n_rows: int, figsize: tuple[float, float], dpi: float) -> tuple[Figure, list]:
    """A figure of ``n_rows`` gridded axes sharing the x axis, and the axes (top first).

    Two settings keep the layout pass and the draw from computing every axis' ticks over
    and over (together ~25 % of a figure's time): titles at a fixed height
    (:data:`_FIXED_TITLE`), and spines left out of ``tight_layout``'s bounding boxes.

    Parameters
    ----------
    n_rows : number of axes, stacked
    figsize : (width, height) of the figure, inches
    dpi : its resolution, pixels per inch
    """
    layout = (int(n_rows), (float(figsize[0]), float(figsize[1])), float(dpi))
    free = _free.get(layout)
    if free:
        fig, axes = free.pop()
        _wipe(fig, axes)
    else:
        with mpl.rc_context(_FIXED_TITLE):
            fig = Figure(figsize=layout[1], dpi=layout[2])
            FigureCanvasAgg(fig)
            axes = list(fig.subplots(layout[0], 1, sharex=True, squeeze=False)[:, 0])
        for ax in axes:
            ax.grid(True, alpha=0.3)
            for spine in ax.spines.values():
                spine.set_in_layout(False)     # inside the tick labels' bounding box anyway
    _layout_of[fig] = layout
    return fig, axes


def give_back(fig: Figure) -> None:
    """Hand back a figure from :func:`take` once it is saved; it must not be used after.
    A figure that did not come from :func:`take` is left alone."""
    layout = _layout_of.pop(fig, None)
    if layout is None:
        return
    free = _free.setdefault(layout, [])
    if len(free) < FREE_PER_LAYOUT:
        free.append((fig, list(fig.axes)))


def empty() -> None:
    """Drop every free figure (their memory goes with them)."""
    _free.clear()


def _wipe(fig: Figure, axes: list) -> None:
    """Reset a used figure to what :func:`take` builds, keeping its axes, ticks and canvas."""
    fig.set_layout_engine(None)
    fig.subplots_adjust(**{k: mpl.rcParams[f"figure.subplot.{k}"] for k in _SUBPLOT_PARAMS})
    label_size = mpl.rcParams["axes.labelsize"]
    for ax in axes:
        for artist in [*ax.lines, *ax.texts, *ax.patches, *ax.collections, *ax.images, *ax.tables,
                       *ax.artists]:
            artist.remove()
        if ax.get_legend() is not None:
            ax.get_legend().remove()
        for loc in ("left", "center", "right"):
            ax.set_title("", loc=loc)
        ax.set_xlabel("")
        ax.set_ylabel("")
        ax.xaxis.label.set_fontsize(label_size)
        ax.yaxis.label.set_fontsize(label_size)
        ax.set_prop_cycle(None)          # the colour cycle starts again
        ax.relim()
        ax.autoscale(True)
