"""Worst-case search (bench/studies/worst_case.py, bench search): determinism, stopping, the case file
flying again to the same robustness, and bad input exiting 2.  Flights of 2 s keep it short."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from bench.cli import main
from bench.errors import ScenarioError, SweepError
from bench.flight.experiment import run_scenario
from bench.studies.sweep.cases import draw_value, load_sweep, parameter_points
from bench.studies.worst_case import CASE_FILE, case_params, search_worst_case, write_case_scenario

SWEEP = """\
base: {baseline: flying_wing_600_baseline, augmented: flying_wing_600_augmented}
set: {duration_s: 2, uncertainty.sensor.noise_std: [0.000873, 0.001745]}
random:
  samples: 4
  seed: 3
  ranges:
    plant.aero_scale.cm_alpha: [0.7, 1.3]
    plant.actuator.wn_rad_s: [30.0, 75.0]
    uncertainty.transport_delay_s: [0.0, 0.02]
    uncertainty.sensor.seed: [0, 1000000]
  integer: [uncertainty.sensor.seed]
  step: {uncertainty.transport_delay_s: 0.0025}
"""

REQUIREMENTS = """\
requirements:
  never_met:
    formula: "always(abs(q_deg_s) <= -1.0)"
    signals: [q_deg_s]
  always_met:
    formula: "always(abs(y - y_model) <= 10.0)"
    signals: [y, y_model]
"""


@pytest.fixture
def files(tmp_path):
    sweep = tmp_path / "mc.yaml"
    sweep.write_text(SWEEP)
    reqs = tmp_path / "reqs.yaml"
    reqs.write_text(REQUIREMENTS)
    return sweep, reqs


def test_a_point_of_the_cube_maps_as_a_monte_carlo_draw_does(files):
    loaded = load_sweep(files[0])
    spec = loaded.sweep.random
    params = case_params(loaded, [0.0, 1.0, 0.37, 0.5])
    assert params == {key: draw_value(spec, key, u) for key, u in zip(spec.ranges, [0.0, 1.0, 0.37, 0.5])}
    assert params["plant.aero_scale.cm_alpha"] == 0.7 and params["plant.actuator.wn_rad_s"] == 75.0
    assert params["uncertainty.transport_delay_s"] == pytest.approx(0.0075)      # 7.4 ms, whole steps
    assert isinstance(params["uncertainty.sensor.seed"], int)
    # the draws are the same numbers they were before draw_value was factored out
    assert all(0.7 <= p["plant.aero_scale.cm_alpha"] <= 1.3 for p in parameter_points(loaded.sweep))


def test_the_same_seed_gives_the_same_search(files):
    sweep, reqs = files
    runs = [search_worst_case(sweep, "augmented", "always_met", budget=3, seed=4, requirements_file=reqs)
            for _ in range(2)]
    assert [vars(r) for r in runs[0].history] == [vars(r) for r in runs[1].history]
    other = search_worst_case(sweep, "augmented", "always_met", budget=1, seed=5, requirements_file=reqs)
    assert other.history[0].params != runs[0].history[0].params


def test_it_stops_at_the_first_violation_or_after_the_budget(files):
    sweep, reqs = files
    found = search_worst_case(sweep, "baseline", "never_met", budget=5, seed=0, requirements_file=reqs)
    assert found.violated and found.runs_used == 1 and found.robustness < 0
    spent = search_worst_case(sweep, "baseline", "always_met", budget=3, seed=0, requirements_file=reqs)
    assert not spent.violated and spent.runs_used == 3 and len(spent.history) == 3
    assert spent.robustness == min(r.robustness for r in spent.history)


def test_the_case_file_flies_again_to_the_same_robustness(files, tmp_path):
    sweep, _ = files
    result = search_worst_case(sweep, "augmented", "alpha_band", budget=2, seed=1)
    path = write_case_scenario(result, tmp_path / "case" / CASE_FILE)
    again = run_scenario(path, plots=False)
    assert again.summary["requirements"]["robustness"]["alpha_band"] == result.robustness
    flown = again.frame.attrs["metadata"]["scenario"]
    assert flown["plant"]["aero_scale"]["cm_alpha"] == result.params["plant.aero_scale.cm_alpha"]


def test_bench_search_writes_the_case_and_its_history(files, tmp_path, capsys):
    sweep, reqs = files
    out = tmp_path / "out"
    code = main(["search", str(sweep), "--requirement", "never_met", "--requirements", str(reqs),
                 "--variant", "baseline", "--budget", "4", "--out", str(out)])
    captured = capsys.readouterr()
    assert code == 1                        # a violating case was found
    assert "run 1/4" in captured.err and "(flew, violates)" in captured.err     # not "(ok)"
    record = json.loads((out / "search.json").read_text())
    assert record["runs_used"] == 1 and record["violated"] is True
    assert (out / CASE_FILE).is_file()


def test_searches_of_two_variants_or_seeds_keep_their_own_default_out(files, tmp_path, monkeypatch):
    """Without --out, a search of another variant or seed went into the first one's directory
    (runs/search/<sweep>_<requirement>) and replaced its case and history."""
    sweep, reqs = files
    monkeypatch.chdir(tmp_path)
    base = ["search", str(sweep), "--requirement", "never_met", "--requirements", str(reqs), "--budget", "1"]
    for extra in (["--variant", "baseline"], ["--variant", "augmented"], ["--variant", "baseline", "--seed", "2"]):
        main(base + extra)
    found = sorted(p.name for p in (tmp_path / "runs" / "search").iterdir() if p.is_dir())
    stem = f"{Path(sweep).stem}_never_met"
    assert found == sorted([f"{stem}_baseline_seed0", f"{stem}_augmented_seed0", f"{stem}_baseline_seed2"])
    for name in found:
        assert json.loads((tmp_path / "runs" / "search" / name / "search.json").read_text())["violated"]


def test_a_search_removes_what_a_killed_one_left_half_written(files, tmp_path):
    """A SIGKILL while search.json or the case file is written leaves its temporary; the next
    search into the --out, holding its lock, removes it."""
    sweep, reqs = files
    out = tmp_path / "out"
    out.mkdir()
    stale = out / ".search.json.k1ll3d.tmp"
    stale.write_text("half")
    main(["search", str(sweep), "--requirement", "never_met", "--requirements", str(reqs),
          "--variant", "baseline", "--budget", "1", "--out", str(out)])
    assert sorted(p.name for p in out.iterdir()) == sorted([CASE_FILE, "search.json"])


def test_a_search_cut_short_between_its_two_files_leaves_no_history_beside_its_case(files, tmp_path,
                                                                                    monkeypatch):
    """Stopped as it wrote its files, a search into an earlier one's --out left its case file
    beside the earlier search.json; search.json is now written last, the earlier one removed."""
    import bench.io.atomic_files
    sweep, reqs = files
    out = tmp_path / "out"
    argv = ["search", str(sweep), "--requirement", "never_met", "--requirements", str(reqs),
            "--variant", "baseline", "--budget", "1", "--out", str(out)]
    main(argv)
    assert (out / "search.json").is_file()

    def stopped(path, obj):
        raise KeyboardInterrupt
    monkeypatch.setattr(bench.io.atomic_files, "write_json", stopped)
    with pytest.raises(KeyboardInterrupt):
        from bench.cli.search import cmd_search
        from bench.cli.app import build_parser
        cmd_search(build_parser().parse_args(argv))
    assert not (out / "search.json").exists() and (out / CASE_FILE).is_file()


def test_a_second_search_into_one_out_is_refused_while_the_first_runs(files, tmp_path, capsys, monkeypatch):
    """Two searches into one --out (the default one is the same for every --variant and
    --seed) each wrote worst_case.yaml and search.json when it finished, so the directory could
    hold one search's case beside the other's history: the second is now refused at once, as
    a second bench run, sweep or evaluate into one --out is."""
    import bench.studies.worst_case
    from bench.io.outdir import DirLock
    sweep, reqs = files
    out = tmp_path / "out"
    monkeypatch.setattr(bench.studies.worst_case, "search_worst_case", lambda *a, **k: pytest.fail("searched"))
    with DirLock(out):                      # the first search, still running
        code = main(["search", str(sweep), "--requirement", "never_met", "--requirements", str(reqs),
                     "--budget", "4", "--out", str(out)])
    assert code == 2
    assert f"--out {out}: another bench process (pid {os.getpid()}) is writing it" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.parametrize("args, match", [
    (["--requirement", "no_such"], "no requirement 'no_such'"),
    (["--requirement", "always_met", "--budget", "0"], "--budget 0"),
    (["--requirement", "always_met", "--variant", "nn"], "no variant 'nn'"),
])
def test_bad_search_input_exits_2_naming_it(files, tmp_path, capsys, args, match):
    sweep, reqs = files
    code = main(["search", str(sweep), "--requirements", str(reqs), "--out", str(tmp_path / "o"), *args])
    assert code == 2
    assert match in capsys.readouterr().err


def test_an_empty_range_exits_2_naming_the_key(files, tmp_path, capsys):
    sweep, reqs = files
    sweep.write_text(SWEEP.replace("[30.0, 75.0]", "[50.0, 50.0]"))
    code = main(["search", str(sweep), "--requirement", "always_met", "--requirements", str(reqs),
                 "--out", str(tmp_path / "o")])
    assert code == 2
    assert "plant.actuator.wn_rad_s" in capsys.readouterr().err
    with pytest.raises(SweepError):
        search_worst_case(sweep, "augmented", "always_met", 3, requirements_file=reqs)


def test_library_refuses_a_budget_below_one(files):
    with pytest.raises(ScenarioError, match="budget"):
        search_worst_case(files[0], "augmented", "always_met", 0, requirements_file=files[1])


def test_a_recovery_requirement_without_a_failure_is_refused_before_flying(files):
    with pytest.raises(ScenarioError, match="'recovery'.*no failures"):
        search_worst_case(files[0], "augmented", "recovery", 3)


def test_a_requirement_read_past_the_runs_end_is_refused_before_flying(files, monkeypatch):
    """The sweep's 2-s cases cannot be judged 5 s in: each would score NaN ('violated')."""
    import bench.studies.worst_case as wc
    files[1].write_text(REQUIREMENTS + '  late:\n    formula: "always(abs(y) <= 1)"\n    signals: [y]\n'
                                       '    after_s: 5\n')
    monkeypatch.setattr(wc, "_run_candidate", lambda *a: pytest.fail("a case flew"))
    with pytest.raises(ScenarioError, match=r"'late'.*read at 5 s.*duration_s = 2 s"):
        search_worst_case(files[0], "augmented", "late", 3, requirements_file=files[1])
