"""Shared fixtures: keep every test's files in its own temporary directory."""

import matplotlib

matplotlib.use("Agg")
