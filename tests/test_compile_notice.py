"""The first run after an install says it is compiling instead of looking hung."""

from bench import compile_notice

KERNELS = compile_notice.KERNELS["polynomial"]


def test_a_missing_kernel_cache_is_announced_once(monkeypatch, tmp_path, capsys):
    monkeypatch.delenv(compile_notice.SAID, raising=False)
    monkeypatch.setattr(compile_notice, "_index_file", lambda spec: tmp_path / "absent.nbi")
    assert compile_notice.announce_compilation(KERNELS) is True
    assert compile_notice.announce_compilation(KERNELS) is False          # once per command
    assert capsys.readouterr().err.count("compiling") == 1


def test_a_cached_kernel_set_is_silent(monkeypatch, tmp_path, capsys):
    monkeypatch.delenv(compile_notice.SAID, raising=False)
    (tmp_path / "present.nbi").write_text("")
    monkeypatch.setattr(compile_notice, "_index_file", lambda spec: tmp_path / "present.nbi")
    assert compile_notice.announce_compilation(KERNELS) is False
    assert capsys.readouterr().err == ""


def test_the_kernels_it_watches_exist():
    """The names in KERNELS are real compiled functions with a cache (so the check means something)."""
    for kernels in compile_notice.KERNELS.values():
        for spec in kernels:
            assert compile_notice._index_file(spec) is not None, spec


def test_each_loop_names_the_kernels_it_compiles():
    """A run checks the cache of its own loop's kernels: a loop no run has used yet does not
    make every later run announce a compilation."""
    from bench.build import assemble
    from bench.runner import loop_kernels
    from bench.scenario import load_scenario
    parts = {name: assemble(load_scenario(name, {"duration_s": 1.0})[0])
             for name in ("simple_augmented", "flying_wing_600_augmented")}
    assert loop_kernels(parts["simple_augmented"].plant, parts["simple_augmented"].controller) \
        == compile_notice.KERNELS["polynomial"]
    wing = parts["flying_wing_600_augmented"]
    expected = "sampled" if wing.plant.sampled_map().native() is not None else "general"
    assert loop_kernels(wing.plant, wing.controller) == compile_notice.KERNELS[expected]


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
            said.append(compile_notice.announce_compilation(KERNELS))
    assert said == [True, False]
    assert capsys.readouterr().err.count("compiling") == 1
    assert compile_notice.CLAIM not in __import__("os").environ      # cleaned up


def test_every_worker_of_a_pool_gets_the_commands_claim(monkeypatch):
    """Workers are forked from a server that may have started before the claim existed
    (``bench reproduce`` starts it first): the claim reaches them through the pool."""
    import os
    from bench.workers import start_forkserver, worker_pool
    monkeypatch.delenv(compile_notice.SAID, raising=False)
    monkeypatch.delenv(compile_notice.CLAIM, raising=False)
    start_forkserver(("os",))                                # running before the claim is made
    with worker_pool(2, ("os",)) as pool:
        claim = os.environ[compile_notice.CLAIM]
        seen = {f.result() for f in [pool.submit(os.getenv, compile_notice.CLAIM) for _ in range(6)]}
    assert seen == {claim}
