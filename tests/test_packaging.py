"""A non-editable install works outside the source tree (opt in: it builds and installs for ~1-2 min).

Run with ``BENCH_TEST_PACKAGING=1 python -m pytest -m packaging tests/test_packaging.py``.
It creates a fresh virtual environment, ``pip install``s this tree (not editable), and runs
``bench reproduce`` from a directory that is not the source tree.
"""

from __future__ import annotations

import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = [pytest.mark.packaging,
              pytest.mark.skipif(not os.environ.get("BENCH_TEST_PACKAGING"),
                                 reason="builds and installs the package; set BENCH_TEST_PACKAGING=1")]


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    env = tmp_path_factory.mktemp("venv")
    venv.create(env, with_pip=True)
    python = env / "bin" / "python"
    subprocess.run([python, "-m", "pip", "install", "--quiet", str(ROOT)], check=True, cwd=env)
    return env


def _site_packages(env: Path) -> Path:
    out = subprocess.run([env / "bin" / "python", "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                         capture_output=True, text=True, check=True)
    return Path(out.stdout.strip())


def test_the_install_ships_scenarios_aircraft_and_data_but_not_benchmarks(installed):
    site = _site_packages(installed)
    shipped = site / "bench" / "_shipped"
    assert (shipped / "scenarios" / "simple_augmented.yaml").is_file()
    assert (shipped / "aircraft" / "flying_wing" / "flying_wing.xml").is_file()
    assert (shipped / "data" / "paper_claims.yaml").is_file()
    assert not (site / "benchmarks").exists() and not (site / "scenarios").exists()


def test_reproduce_runs_from_outside_the_source_tree(installed, tmp_path):
    out = tmp_path / "x"
    proc = subprocess.run([installed / "bin" / "bench", "reproduce", "--cases", "simple", "--set", "duration_s=2",
                           "--out", str(out)], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert (out / "report.md").is_file() and (out / "simple_augmented" / "summary.json").is_file()
