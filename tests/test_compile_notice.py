"""The first run after an install says it is compiling instead of looking hung."""

from bench import compile_notice


def test_a_missing_kernel_cache_is_announced_once(monkeypatch, tmp_path, capsys):
    monkeypatch.delenv(compile_notice.SAID, raising=False)
    monkeypatch.setattr(compile_notice, "_index_file", lambda spec: tmp_path / "absent.nbi")
    assert compile_notice.announce_compilation() is True
    assert compile_notice.announce_compilation() is False          # once per command
    assert capsys.readouterr().err.count("compiling") == 1


def test_a_cached_kernel_set_is_silent(monkeypatch, tmp_path, capsys):
    monkeypatch.delenv(compile_notice.SAID, raising=False)
    (tmp_path / "present.nbi").write_text("")
    monkeypatch.setattr(compile_notice, "_index_file", lambda spec: tmp_path / "present.nbi")
    assert compile_notice.announce_compilation() is False
    assert capsys.readouterr().err == ""


def test_the_kernels_it_watches_exist():
    """The names in KERNELS are real compiled functions with a cache (so the check means something)."""
    for spec in compile_notice.KERNELS:
        assert compile_notice._index_file(spec) is not None, spec


def test_workers_of_one_command_announce_once_between_them(monkeypatch, tmp_path, capsys):
    """Each worker has its own environment (SAID unset in each): the claim file they share
    lets only the first print."""
    monkeypatch.delenv(compile_notice.SAID, raising=False)
    monkeypatch.delenv(compile_notice.CLAIM, raising=False)
    monkeypatch.setattr(compile_notice, "_index_file", lambda spec: tmp_path / "absent.nbi")
    with compile_notice.one_notice_among_workers():
        said = []
        for _ in range(2):                                   # two workers
            monkeypatch.delenv(compile_notice.SAID, raising=False)
            said.append(compile_notice.announce_compilation())
    assert said == [True, False]
    assert capsys.readouterr().err.count("compiling") == 1
    assert compile_notice.CLAIM not in __import__("os").environ      # cleaned up
