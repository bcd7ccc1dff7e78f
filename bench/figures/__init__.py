"""Figures and views: matplotlib figures of a run, a comparison and a sweep, and the
interactive HTML view (bokeh).  They read logs and analysis results, never the objects that
flew.
"""

#: The overlay figures of a comparison (``overlay_<name>.png``, :data:`bench.figures.compare_plots.OVERLAYS`),
#: in the order a reader takes them; here, without matplotlib, for the report that lists them.
OVERLAY_NAMES = ("response", "controls", "nn", "errors", "difference")
