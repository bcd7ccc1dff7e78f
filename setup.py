"""Package layout for setuptools (the metadata is in pyproject.toml).

The source tree keeps ``scenarios/``, ``aircraft/`` and ``data/`` at the top level,
beside ``bench/`` and ``controllers/``.  A wheel may not put top-level data
directories into ``site-packages``, so they are shipped as package data under
``bench/_shipped/`` (found there by :mod:`bench.resources`).  Code packages are
found, not listed, so that new sub-packages of ``bench`` or ``controllers`` are
installed without editing this file; ``benchmarks/`` (timing scripts) is not
installed.
"""

from setuptools import find_packages, setup

SHIPPED = ("scenarios", "aircraft", "data")

setup(
    packages=find_packages(include=["bench", "bench.*", "controllers", "controllers.*"])
    + [f"bench._shipped.{name}" for name in SHIPPED],
    package_dir={f"bench._shipped.{name}": name for name in SHIPPED},
    package_data={f"bench._shipped.{name}": ["**/*"] for name in SHIPPED},
    exclude_package_data={f"bench._shipped.{name}": ["**/__pycache__/*", "**/*.pyc"] for name in SHIPPED},
)
