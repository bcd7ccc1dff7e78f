"""The first run after an install says it is compiling instead of looking hung."""

import os
import subprocess
import sys
import textwrap

import numba
import pytest

from bench.flight import compile_notice


@pytest.fixture(autouse=True)
def _not_said_yet(monkeypatch):
    monkeypatch.setattr(compile_notice, "_said", False)


def test_a_compilation_is_announced_once(capsys):
    @numba.njit
    def twice(x):
        return 2 * x

    with compile_notice.announce_compilation():
        twice(1)
        twice(1.5)                   # a second signature: compiles again, says nothing more
    assert capsys.readouterr().err.count("compiling") == 1


def test_nothing_is_announced_outside_the_block(capsys):
    @numba.njit
    def thrice(x):
        return 3 * x

    thrice(1)
    with compile_notice.announce_compilation():
        thrice(1)                    # compiled already
    assert capsys.readouterr().err == ""


def test_the_first_run_says_it_compiles_and_a_cached_run_does_not(tmp_path):
    """A cached kernel loaded from numba's cache raises no compile event."""
    (tmp_path / "kernel.py").write_text(textwrap.dedent("""
        import numba

        @numba.njit(cache=True)
        def kernel(x):
            return x + 1
    """))
    script = ("from bench.flight.compile_notice import announce_compilation\n"
              "import kernel\n"
              "with announce_compilation():\n"
              "    kernel.kernel(1)\n")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
           "PYTHONPATH": os.pathsep.join([str(tmp_path), *(p for p in sys.path if p)])}
    runs = [subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True,
                           text=True, timeout=120, check=True) for _ in range(2)]
    assert compile_notice.NOTICE in runs[0].stderr
    assert compile_notice.NOTICE not in runs[1].stderr, runs[1].stderr
