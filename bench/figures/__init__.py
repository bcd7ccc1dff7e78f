"""Figures and views: matplotlib figures of a run, a comparison and a sweep, and the
interactive HTML view (bokeh).  They read logs and analysis results, never the objects that
flew.
"""
