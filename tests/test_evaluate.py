"""bench evaluate: the variants it compares, its files, resuming, and its refusals."""

from __future__ import annotations

import json

import pytest

import bench.report.evaluate as ev
from bench.cli import main
from bench.errors import ScenarioError
from bench.report.evaluate import Budgets, evaluate, variants_of

#: Tiny budgets for the simple example: coarse bisections, no Monte Carlo, no search.
TINY = Budgets(monte_carlo_draws=0, search_runs=0, delay_tolerance_s=1e-3, delay_native_dt=True,
               gain_tolerance_db=6.0)
SHORT = {"duration_s": 3.0}


def test_the_variants_are_the_baseline_and_each_scenarios_law():
    names = [(v.name, v.law) for v in variants_of(["flying_wing_600_augmented", "flying_wing_600_mrac",
                                                    "flying_wing_600_l1"])]
    assert names == [("baseline", "none"), ("nn", "nn"), ("mrac", "mrac"), ("l1", "l1")]


def test_a_baseline_scenario_adds_only_the_baseline():
    assert [v.name for v in variants_of(["flying_wing_600_baseline", "flying_wing_600_mrac"])] == \
        ["baseline", "mrac"]


def _families():
    """Each shipped ``<family>_baseline`` with the shipped ``<family>_*`` that enable a law."""
    from bench.config.scenario import SCENARIO_DIR, load_scenario
    names = sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))
    for base in (n for n in names if n.endswith("_baseline")):
        prefix = base[:-len("baseline")]
        yield base, [n for n in names if n.startswith(prefix) and n != base
                     and load_scenario(n)[0].adaptive is not None]


@pytest.mark.parametrize("baseline, laws", list(_families()), ids=lambda v: v if isinstance(v, str) else "")
def test_every_shipped_family_of_laws_can_be_scored_together(baseline, laws):
    """A shipped law flies its family's aircraft, controller, command, step and duration:
    bench evaluate takes the whole family (wing_rock_nn once had a step of its own)."""
    assert len(laws) >= 1
    assert len(variants_of([baseline, *laws])) == 1 + len(laws)


def test_variants_of_different_aircraft_are_refused_naming_both():
    with pytest.raises(ScenarioError, match=r"flying_wing_600_augmented.*f16_600_mrac|f16_600_mrac.*"
                                            r"flying_wing_600_augmented"):
        variants_of(["flying_wing_600_augmented", "f16_600_mrac"])


def test_a_scenario_given_twice_is_refused(tmp_path, capsys):
    """Twice the same scenario (by name, or by name and path) gave duplicate scorecard columns."""
    from bench.config.scenario import resolve_path
    with pytest.raises(ScenarioError, match=r"scenario 'simple_augmented' is given twice"):
        variants_of(["simple_augmented", "simple_mrac", "simple_augmented"])
    assert main(["evaluate", str(resolve_path("simple_augmented")), "simple_augmented", "--quick",
                 "--out", str(tmp_path / "o"), "--quiet"]) == 2
    assert "is given twice" in capsys.readouterr().err and not (tmp_path / "o").exists()


def test_the_scorecard_states_the_budgets_it_flew(tmp_path):
    """Bisected on the scenario's own 1-ms step, the delay margin said 'to 1 ms' only by
    luck ('to 2.5 ms' under --quick on wing rock); a Monte Carlo and a search with no ranges
    file to draw from said '20 draws per variant' and nothing."""
    from dataclasses import replace
    from bench.report.scorecard import markdown
    card = evaluate(["simple_augmented"], tmp_path, replace(TINY, monte_carlo_draws=20, search_runs=20,
                                                           delay_tolerance_s=2.5e-3), overrides=SHORT)
    head = markdown(card).splitlines()[2]
    assert "delay margin in the scenario's own steps (1 ms)" in head
    assert "Monte Carlo not run (no ranges file for this aircraft: --ranges)" in head
    assert "worst-case search not run (it needs a ranges file and a --requirement)" in head


def test_the_scorecard_files_hold_every_variant(tmp_path):
    card = evaluate(["simple_augmented"], tmp_path, TINY, overrides=SHORT)
    for name in ("scorecard.json", "scorecard.md", "scorecard.png"):
        assert (tmp_path / name).stat().st_size > 0
    saved = json.loads((tmp_path / "scorecard.json").read_text())
    assert set(saved["variants"]) == {"baseline", "nn"}
    for v in saved["variants"].values():
        assert {"nominal", "delay_margin", "gain_up", "gain_down"} <= set(v)
        assert v["gain_down"]["margin_db"] <= 0.0 <= v["gain_up"]["margin_db"]
    assert card["variants"]["nn"]["nominal"]["peak_tracking_error_pct"] < \
        card["variants"]["baseline"]["nominal"]["peak_tracking_error_pct"]      # the paper's Fig. 5
    md = (tmp_path / "scorecard.md").read_text()
    assert "time-delay margin" in md and "| nn" not in md.split("\n")[0]


def test_an_evaluation_resumes_from_its_finished_jobs(tmp_path, monkeypatch):
    evaluate(["simple_augmented"], tmp_path, TINY, overrides=SHORT)
    first = json.loads((tmp_path / "scorecard.json").read_text())

    def no_flying(job):
        raise AssertionError(f"{job.name} flew again")
    monkeypatch.setattr(ev, "run_job", no_flying)
    again = evaluate(["simple_augmented"], tmp_path, TINY, overrides=SHORT)
    assert again["variants"]["nn"]["delay_margin"] == first["variants"]["nn"]["delay_margin"]


def test_changed_inputs_fly_again(tmp_path, monkeypatch):
    evaluate(["simple_augmented"], tmp_path, TINY, overrides=SHORT)
    flown = []
    real = ev.run_job
    monkeypatch.setattr(ev, "run_job", lambda job: flown.append(job.name) or real(job))
    evaluate(["simple_augmented"], tmp_path, TINY, overrides={"duration_s": 2.0})
    assert len(flown) == 8                       # 4 jobs x 2 variants


def test_an_evaluation_removes_what_a_killed_one_left_half_written(tmp_path):
    """A SIGKILL while a part, a worst case or a scorecard file is written leaves its
    temporary (``.<name>.*.tmp``, :func:`bench.io.atomic_files.atomic_write`); the next
    evaluation into the --out, holding its lock, removes them, as a sweep does in its own."""
    evaluate(["simple_augmented"], tmp_path, TINY, overrides=SHORT)
    stale = [tmp_path / ".scorecard.png.k1ll3d.tmp", tmp_path / "parts" / "nn" / ".nominal.json.k1ll3d.tmp",
             tmp_path / "worst_case" / ".nn.yaml.k1ll3d.tmp"]
    for path in stale:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("half")
    evaluate(["simple_augmented"], tmp_path, TINY, overrides=SHORT)
    assert not [p for p in stale if p.exists()]
    assert (tmp_path / "parts" / "nn" / "nominal.json").is_file()


def test_a_scorecard_cut_short_has_no_scorecard_json_beside_the_previous_figure(tmp_path, monkeypatch):
    """Stopped while its figure is drawn, an evaluation into the --out of an earlier one left
    its new scorecard.json and .md beside the earlier scorecard.png and .html, a set that
    read as finished; scorecard.json is now written last, the earlier one removed first."""
    import bench.report.scorecard as scorecard
    evaluate(["simple_augmented"], tmp_path, TINY, overrides=SHORT)
    assert (tmp_path / "scorecard.json").is_file()

    def interrupted(card, path):
        raise KeyboardInterrupt
    monkeypatch.setattr(scorecard, "write_figure", interrupted)
    with pytest.raises(KeyboardInterrupt):
        evaluate(["simple_augmented"], tmp_path, TINY, overrides={"duration_s": 2.0})
    assert not (tmp_path / "scorecard.json").exists()
    monkeypatch.undo()
    card = evaluate(["simple_augmented"], tmp_path, TINY, overrides={"duration_s": 2.0})
    assert json.loads((tmp_path / "scorecard.json").read_text())["overrides"] == card["overrides"]


@pytest.mark.parametrize("damage", ["[1]", "result: {}", "result: null"], ids=["list", "empty-result", "no-result"])
def test_a_damaged_part_flies_its_job_again_not_a_traceback(tmp_path, monkeypatch, damage):
    """A part that is JSON but not a job's record (a list; a record with its fingerprint whose
    result is empty or missing) is flown again, as an unreadable one is: it was taken as the
    job's result and the command died with an AttributeError or a KeyError in the scorecard."""
    evaluate(["simple_augmented"], tmp_path, TINY, overrides=SHORT)
    first = json.loads((tmp_path / "scorecard.json").read_text())
    part = tmp_path / "parts" / "nn" / "nominal.json"
    if damage == "[1]":
        part.write_text(damage)
    else:
        record = json.loads(part.read_text())
        record["result"] = {} if damage == "result: {}" else None
        part.write_text(json.dumps(record))
    flown = []
    real = ev.run_job
    monkeypatch.setattr(ev, "run_job", lambda job: flown.append((job.variant.name, job.name)) or real(job))
    again = evaluate(["simple_augmented"], tmp_path, TINY, overrides=SHORT)
    assert flown == [("nn", "nominal")]
    assert json.loads(part.read_text())["result"]["kind"] == "nominal"
    for key in ("peak_tracking_error_pct", "departed"):
        assert again["variants"]["nn"]["nominal"][key] == first["variants"]["nn"]["nominal"][key]


def test_an_edited_parent_scenario_flies_again(tmp_path, monkeypatch):
    """A job's inputs include what its scenario extends, not only the file named."""
    parent, child = tmp_path / "parent.yaml", tmp_path / "child.yaml"
    parent.write_text("extends: simple_augmented\nduration_s: 3.0\n")
    child.write_text("extends: parent.yaml\n")
    evaluate([str(child)], tmp_path / "ev", TINY)
    parent.write_text("extends: simple_augmented\nduration_s: 2.0\n")
    flown = []
    real = ev.run_job
    monkeypatch.setattr(ev, "run_job", lambda job: flown.append(job.name) or real(job))
    evaluate([str(child)], tmp_path / "ev", TINY)
    assert len(flown) == 8


@pytest.mark.parametrize("args, expect", [
    (["--draws", "-1"], "--draws"),
    (["--search-runs", "-2"], "--search-runs"),
    (["--workers", "0"], "--workers"),
    (["--ranges", "envelope"], "random"),
    (["--set", "nn.gamma1=-1"], "nn.gamma1"),
    (["--failures", "no_such_set"], "--failures no_such_set"),
    (["--set", "plant.aero_scale.cm_alpha=0.8"], "key 'random.ranges.plant.aero_scale.cm_alpha': drawn in every case"),
    (["--requirements", "no_such_file"], "no_such_file"),
    (["--requirement", "no_such_requirement"], "no_such_requirement"),
    # the draws replaced the ranges file's samples unvalidated: 1e8 of them would have flown
    (["--draws", "100000000"], "--draws 100000000: the Monte Carlo over "),
])
def test_bad_evaluate_input_exits_2_naming_it(args, expect, tmp_path, capsys):
    assert main(["evaluate", "flying_wing_600_augmented", "--quick", "--out", str(tmp_path / "o"),
                 "--quiet", *args]) == 2
    assert expect in capsys.readouterr().err
    assert not (tmp_path / "o").exists()           # refused before anything flew or was written


def test_a_failure_case_the_plant_cannot_take_is_refused_before_anything_flies(tmp_path, capsys):
    assert main(["evaluate", "simple_baseline", "simple_mrac", "--quick", "--failures", "failures_600",
                 "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--failures failures_600: case 'elevon_stuck' on variant 'baseline'" in err
    assert "plant 'simple_true' has no surface the bench can fail" in err
    assert not (tmp_path / "o").exists()



def test_a_sensor_entry_beyond_the_measurement_is_refused_naming_the_set_and_case(tmp_path, capsys):
    """The entry is checked against the plant's states before anything flies, not when the
    case's plant is built after the margins have flown."""
    path = tmp_path / "set.yaml"
    path.write_text("cases: {a: [{type: sensor_stuck, entry: 9, start_s: 1}]}\n")
    assert main(["evaluate", "simple_augmented", "--quick", "--failures", str(path),
                 "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert (f"--failures {path}: key 'cases.a[0].entry' (sensor_stuck): 9, but the measurement x "
            f"has 2 entries (0 .. 1)") in err
    assert not (tmp_path / "o").exists()


def test_a_requirement_read_past_a_flights_end_is_refused_before_anything_flies(tmp_path, capsys):
    path = tmp_path / "reqs.yaml"
    path.write_text('requirements:\n  late:\n    formula: "eventually[0:5](abs(y) <= 1)"\n    signals: [y]\n')
    assert main(["evaluate", "simple_augmented", "--quick", "--set", "duration_s=1", "--requirements",
                 str(path), "--out", str(tmp_path / "o"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{path}: requirement 'late'" in err and "duration_s = 1 s" in err and "nominal flight" in err
    assert not (tmp_path / "o").exists()


def test_a_command_that_never_moves_is_warned_of_and_its_margins_not_judged(tmp_path, capsys):
    """With the command starting after the run's end, every margin was '0 (fails without
    delay)' and '0 (fails as designed)', from a tracking error in % of a y_model of 0."""
    assert main(["evaluate", "simple_augmented", "--set", "duration_s=1", "--quick", "--workers", "1",
                 "--out", str(tmp_path / "o"), "--quiet"]) == 0
    out, err = capsys.readouterr()
    assert err.count("bench: warning: command.start_s = 1 s is at or after the run's end") == 1
    assert "| time-delay margin, ms | cannot be judged (y_model never moves) |" in out
    assert "fails without delay" not in out and "fails as designed" not in out
    card = json.loads((tmp_path / "o" / "scorecard.json").read_text())
    assert {card["variants"][v][m]["status"] for v in ("baseline", "nn")
            for m in ("delay_margin", "gain_up", "gain_down")} == {"cannot_be_judged"}


def test_a_failure_case_adds_to_the_scenarios_own_failures():
    """A scenario flying with its own sensor bias keeps it under each case, and the case's
    recovery is judged from the case's first failure, not the scenario's."""
    own = {"type": "sensor_bias", "entry": 0, "value": 0.01, "start_s": 1.0}
    (v,) = variants_of(["simple_baseline"], {"failures": [own]})
    case = {"type": "effectiveness_loss", "fraction": 0.5, "start_s": 3.0}
    (job,) = ev.failure_jobs([v], [("half", {"failures": [case]})])
    flown = job.params["overrides"]["failures"]
    assert [f["type"] for f in flown] == ["sensor_bias", "effectiveness_loss"]
    assert flown[0]["value"] == 0.01 and flown[1]["fraction"] == 0.5
    assert job.params["start_s"] == 3.0
    result = ev.run_job(job)
    from bench.studies.failure_outcome import outcome_of
    both, _ = outcome_of(v.scenario, {**v.overrides, **job.params["overrides"]}, start_s=3.0)
    case_only, _ = outcome_of(v.scenario, {**v.overrides, "failures": [case]}, start_s=3.0)
    assert result["peak_error_after_failure"] == both.peak_error != case_only.peak_error


def test_mixed_aircraft_exit_2(capsys, tmp_path):
    assert main(["evaluate", "flying_wing_600_augmented", "f16_600_mrac", "--out", str(tmp_path)]) == 2
    assert "differ in" in capsys.readouterr().err


def test_a_flight_scorecard_holds_failures_monte_carlo_and_the_worst_case(tmp_path):
    """Every part of the flight evaluation at small budgets: one failure case, two draws, a
    two-run search whose case file flies again.  The shipped recovery requirement is read 5 s
    after the failure: the run lasts that long (a shorter one is refused)."""
    from bench.config.scenario import load_scenario
    failures = tmp_path / "one_failure.yaml"
    failures.write_text("cases:\n  half_elevon:\n    - {type: effectiveness_loss, fraction: 0.5, "
                        "start_s: 0.5}\n")
    budgets = Budgets(monte_carlo_draws=2, search_runs=2, delay_tolerance_s=2.5e-3,
                      delay_native_dt=True, gain_tolerance_db=6.0)
    card = evaluate(["flying_wing_600_augmented"], tmp_path / "ev", budgets,
                    overrides={"duration_s": 5.5}, failures=failures)
    for name, v in card["variants"].items():
        f = v["failures"]["half_elevon"]
        assert f["runs"] == 1 and isinstance(f["recovered"], bool)     # judged against the nominal job
        assert f["reference_final_window_peak_error"] == v["nominal"]["final_window_peak_error"]
        assert set(v["nominal"]["requirements"]) >= {"alpha_band", "q_limit", "elevon_off_stop"}
        assert v["monte_carlo"]["draws"] == 2
        wc = v["worst_case"]
        assert 1 <= wc["runs"] <= 2
        scenario, _ = load_scenario(wc["case_file"])             # the found case flies again
        assert scenario.duration_s == 5.5
    assert "half_elevon" in (tmp_path / "ev" / "scorecard.md").read_text()


def test_an_evaluation_on_dask_workers_gives_the_local_scorecard(tmp_path):
    """The same jobs on a real dask scheduler and two worker processes: the same results."""
    pytest.importorskip("dask.distributed")
    from dask.distributed import Client
    from dask_processes import DaskProcesses
    local = evaluate(["simple_augmented"], tmp_path / "local", TINY, overrides=SHORT)
    with DaskProcesses(2, tmp_path / "cluster") as cluster, Client(cluster.address) as client:
        remote = evaluate(["simple_augmented"], tmp_path / "dask", TINY, overrides=SHORT, dask=client)
    for name in ("baseline", "nn"):
        for measure in ("nominal", "delay_margin", "gain_up", "gain_down"):
            got, want = dict(remote["variants"][name][measure]), dict(local["variants"][name][measure])
            got.pop("wall_time_s"), want.pop("wall_time_s")
            assert got == want, (name, measure)


def test_a_worker_that_dies_during_evaluate_is_one_line_exit_1_keeping_the_finished_jobs(tmp_path, capsys):
    """A worker killed mid-job (as by the out-of-memory killer): one line naming what is kept
    and how to go on, exit 1, no traceback."""
    from worker_killer import kill_a_worker_soon
    killer = kill_a_worker_soon()
    code = main(["evaluate", "simple_augmented", "--quick", "--draws", "0", "--search-runs", "0",
                 "--workers", "2", "--quiet", "--out", str(tmp_path / "ev")])
    killer.join(timeout=5)
    err = capsys.readouterr().err
    assert code == 1, err
    assert "a worker process died" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert f"kept in {tmp_path / 'ev' / 'parts'}" in err and "run the same command again" in err


def test_a_baseline_whose_linear_loop_is_unstable_predicts_no_margin(tmp_path):
    """The simple example's true plant, linearised, is unstable under the nominal controller:
    the scorecard printed 'delay margin 0.0 ms (-0.5 ms less the ZOH's dt/2); gain margin up
    +3.42 dB', where bench delay-margin and gain-margin say the loop is unstable."""
    from bench.report.scorecard import markdown
    card = evaluate(["simple_augmented"], tmp_path, TINY, overrides=SHORT)
    assert card["variants"]["baseline"]["delay_margin"]["linear"]["linear_closed_loop_stable"] is False
    md = markdown(card)
    assert ("Linear prediction for the baseline (loop broken at the plant input): the linearised loop is "
            "unstable without delay and at unit gain, so it predicts no margin.") in md
    assert "less the ZOH" not in md and "gain margin up +" not in md


def test_a_progress_line_says_what_a_margin_status_means():
    """The progress line of a margin job is the study's own wording: a downward gain margin
    still flying at -40 dB printed as '-40.00 dB (above_max)'."""
    from bench.report.evaluate import one_line
    gain = {"kind": "gain_down", "status": "above_max", "margin_db": -40.0, "first_failing_db": None}
    assert one_line(gain) == "beyond -40.00 dB (still flies at the largest change tried)"
    delay = {"kind": "delay_margin", "status": "found", "margin_s": 0.079, "first_failing_s": 0.080}
    assert one_line(delay) == "79.0 ms (flies at 79.0 ms, fails at 80.0 ms)"
