"""Numba's cache is keyed by the sources of the compiled code: an edit there recompiles, an
edit elsewhere does not."""

from __future__ import annotations

from controllers import compiled_cache


def _tree(root, kernel: str, notes: str) -> None:
    for package in compiled_cache._PACKAGES:
        (root / package).mkdir(exist_ok=True)
    (root / "controllers" / "kernels.py").write_text(kernel)
    (root / "bench" / "notes.py").write_text(notes)


def test_the_digest_follows_the_compiled_sources_not_a_file_that_only_names_numba(tmp_path, monkeypatch):
    monkeypatch.setattr(compiled_cache, "_ROOT", tmp_path)
    kernel = "import numba\n\n@numba.njit(cache=True)\ndef f(x):\n    return x\n"
    _tree(tmp_path, kernel, '"""Workers start before numba is used."""\n')
    digest = compiled_cache.source_digest()

    _tree(tmp_path, kernel, '"""Workers start before numba is used, and more."""\n')
    assert compiled_cache.source_digest() == digest          # a docstring naming numba

    _tree(tmp_path, kernel.replace("return x", "return 2 * x"), '"""Workers."""\n')
    assert compiled_cache.source_digest() != digest          # the compiled code itself

    _tree(tmp_path, kernel, "def g():\n    from numba.core import event\n")
    assert compiled_cache.source_digest() != digest          # a function-level import counts
