"""A clone's ``git status`` stays clean after the README's commands (the files they leave are ignored).

The clone is a fresh repository holding this tree's ``.gitignore``; the commands run in it as a
user runs them from a clone's top directory, with their default output paths.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from bench.cli import main

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(shutil.which("git") is None, reason="needs git")


def _git(cwd: Path, *args: str) -> str:
    return subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=cwd,
                          check=True, capture_output=True, text=True).stdout


def test_git_status_is_clean_after_reproduce_run_and_view(tmp_path, monkeypatch):
    clone = tmp_path / "clone"
    clone.mkdir()
    _git(clone, "init", "-q")
    shutil.copy(ROOT / ".gitignore", clone / ".gitignore")
    _git(clone, "add", ".gitignore")
    _git(clone, "commit", "-q", "-m", "ignore rules")
    monkeypatch.chdir(clone)

    assert main(["reproduce", "--set", "duration_s=1", "--cases", "simple", "--workers", "1"]) == 0
    assert main(["run", "simple_baseline", "--set", "duration_s=1", "--no-plots"]) == 0
    assert main(["view", "reproduce/simple_augmented", "runs/simple_baseline"]) in (0, 2)  # 2: no bokeh
    left = sorted(p.name for p in clone.iterdir())
    assert ".reproduce.lock" in left     # the commands did leave their files here ...
    assert _git(clone, "status", "--porcelain", "--untracked-files=all") == ""   # ... all ignored
