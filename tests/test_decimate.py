"""The display envelope keeps what a screen could show of a long series."""

import numpy as np

from bench.figures.decimate import DISPLAY_BUCKETS, envelope


def test_a_one_sample_spike_and_the_extremes_survive():
    t = np.arange(100_001) * 1e-3
    y = np.sin(t)
    y[5000], y[70_001] = 7.0, -3.0
    td, yd = envelope(t, y)
    assert td.size <= 2 * DISPLAY_BUCKETS + 2 * 100_001 // DISPLAY_BUCKETS
    assert yd.max() == 7.0 and yd.min() == -3.0
    assert np.all(np.diff(td) >= 0.0)                      # still a time series


def test_chatter_keeps_its_full_band():
    """A signal switching every sample (the exact sign term) stays a band of full height."""
    t = np.arange(40_001) * 2.5e-3
    y = np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)
    _, yd = envelope(t, y)
    assert set(np.unique(yd)) == {-1.0, 1.0}
