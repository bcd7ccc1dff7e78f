"""``bench reproduce`` on a shortened case list: the report, its figures, claims, missing cases."""

from __future__ import annotations

import re

import pytest
import yaml

from bench.cli import main
from bench.report import (FAILS, HOLDS, PAPER_FILE, PARTIAL, UNAVAILABLE, VERDICTS, load_paper,
                          reproduce)

LINK = re.compile(r"!?\[[^\]]*\]\(([^)]+)\)")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """The simple-example cases, 5 s each, through the command line."""
    out = tmp_path_factory.mktemp("reproduce")
    rc = main(["reproduce", "--out", str(out), "--set", "duration_s=5", "--cases", "simple"])
    return rc, out


def test_reproduce_writes_every_figure_the_report_links_to(quick):
    rc, out = quick
    assert rc == 0
    report = (out / "report.md").read_text()
    links = LINK.findall(report)
    images = [l for l in links if l.endswith(".png")]
    assert images, "the report links no figure"
    for link in links:
        assert not link.startswith("/"), f"absolute link {link}"
        assert (out / link).is_file(), f"report links {link}, which was not written"
    # the simple example's figures 5-12 are all there, embedded; the flight ones were not run
    for number in range(5, 13):
        assert re.search(rf"### Fig\. {number}:.*\n\n!\[", report), f"Fig. {number} not embedded"
    for number in range(14, 20):
        assert re.search(rf"### Fig\. {number}:.*\n\n\*Not produced", report), f"Fig. {number}"
    assert "duration_s=5" in report  # a shortened run says so
    assert (out / "report.html").is_file()
    assert (out / "compare_simple" / "metrics.csv").is_file()


def test_a_comparison_s_overlays_are_listed_response_first(quick):
    from bench.figures import OVERLAY_NAMES
    _, out = quick
    report = (out / "report.md").read_text()
    listed = re.findall(r"\(compare_simple/overlay_(\w+)\.png\)", report)
    assert listed[0] == "response" and listed == [n for n in OVERLAY_NAMES if n in listed]


def test_reproduce_draws_only_the_case_figures_the_report_shows(quick):
    """Fig. 5 and 6 are simple_baseline's response and phase plots: its other figures are
    not drawn (its interactive view holds every signal)."""
    _, out = quick
    assert {p.name for p in (out / "simple_baseline").glob("*.png")} == {"response.png", "phase.png"}
    assert (out / "simple_baseline" / "view.html").is_file()


def test_without_an_interactive_view_every_figure_of_a_case_is_drawn(tmp_path, monkeypatch):
    """Without Bokeh there is no view.html: the figures are then all a case has to show."""
    import bench.figures.plots
    monkeypatch.setattr(bench.figures.plots, "write_view_beside", lambda *args, **kwargs: None)
    reproduce(tmp_path / "r", overrides=["duration_s=1"], cases=["simple_baseline"], workers=1,
              progress=lambda line: None)
    drawn = {p.name for p in (tmp_path / "r" / "simple_baseline").glob("*")}
    assert {"response.png", "phase.png", "errors.png", "controls.png"} <= drawn
    assert "view.html" not in drawn
    report = (tmp_path / "r" / "report.md").read_text()
    assert "A linked case name opens" not in report and "](simple_baseline/view.html)" not in report
    assert "No case has an interactive view: it needs the optional bokeh package" in report


def test_all_figures_draws_every_figure_of_a_case(tmp_path):
    rc = main(["reproduce", "--out", str(tmp_path / "r"), "--set", "duration_s=1",
               "--cases", "simple_baseline", "--all-figures", "--workers", "1"])
    assert rc == 0
    drawn = {p.name for p in (tmp_path / "r" / "simple_baseline").glob("*.png")}
    assert {"response.png", "phase.png", "errors.png", "controls.png"} <= drawn
    # 1 s is before the first command step: nothing to judge the claims against (not a crash)
    report = (tmp_path / "r" / "report.md").read_text()
    assert "the response model never left zero" in report


def test_reproduce_judges_the_simple_claims_and_not_the_others(quick):
    _, out = quick
    report = (out / "report.md").read_text()
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^\| `(\w+)` \|.*\| \*\*(.+?)\*\* \|$",
                                                         report, re.M)}
    ids = [c["id"] for c in load_paper()["claims"]]
    assert sorted(rows) == sorted(ids)
    # Over the first 5 s (the first command transition) the paper's simple-example claims hold:
    # the NN keeps the error far inside 2.5 %, and the unstable true plant (Eq. 38) under the
    # nominal law is already more than 25 % off its model in the last quarter.
    assert rows["simple_nn_tracks"] == HOLDS
    assert rows["simple_baseline_fails"] == HOLDS
    # Fig. 11 only in part: the control is of the nominal's order, but the exact sign term
    # of Eq. (31) sampled at 1 kHz chatters (hundreds of reversals a second).
    assert rows["simple_control_smooth"] == PARTIAL
    assert all(rows[i] == "not run" for i in ids if i.startswith("flight_"))


def test_the_report_gives_every_threshold_its_reason(quick):
    _, out = quick
    report = (out / "report.md").read_text()
    for claim in load_paper()["claims"]:
        for name, v in claim["criteria"].items():
            assert v.get("reason"), f"{claim['id']}.{name} has no reason"
            assert f"`{claim['id']}` {name} = {v['value']:g}: {v['reason']}" in report


def test_the_report_ablates_the_augmented_case_and_lists_its_assumptions(quick):
    _, out = quick
    report = (out / "report.md").read_text()
    assert "### `simple_augmented`" in report and "**Which element carries the tracking:**" in report
    assert (out / "ablation_simple_augmented" / "ablation.csv").is_file()
    assert "`simple_augmented` K_z > 0 and K_v > 0 (Eq. 31): **meets**" in report


def test_the_reports_ablation_is_the_one_bench_ablate_computes(quick):
    """The report's ablation takes its shipped row from the case's own run and flies each
    variant as a job of its own; its table and conclusion are those of one ``ablate``."""
    import json

    from bench.studies.ablation import ablate
    _, out = quick
    reported = json.loads((out / "ablation_simple_augmented" / "ablation.json").read_text())
    alone = json.loads(json.dumps(ablate("simple_augmented", ["duration_s=5"]).as_dict()))
    assert reported == alone


def test_an_ablation_with_a_variant_that_failed_names_it(tmp_path):
    from bench.report.cases import CaseResult, VariantResult, finish_ablation
    case = {"name": "simple_augmented", "scenario": "simple_augmented"}
    shipped = CaseResult(case, "ran")
    flown = [VariantResult("simple_augmented", "robust_off", error="ValueError: bad"),
             VariantResult("simple_augmented", "nn_off", row={"variant": "nn_off"})]
    assert finish_ablation(case, [], {"shipped": shipped}, flown, tmp_path) == "robust_off: ValueError: bad"
    assert not (tmp_path / "ablation_simple_augmented").exists()


def _case(name):
    return {"name": name, "scenario": name}


def test_the_nn_off_variant_is_the_baseline_case_that_flies_the_same_scenario():
    """simple_baseline is simple_augmented without the NN, whatever the overrides; the
    300 ft/s baseline is not the 600 ft/s case without it, and a case is not its own."""
    from bench.report.cases import ablation_variants, case_scenario, variants_flown_as_cases

    def scenarios(names, overrides):
        return {name: case_scenario(_case(name), overrides) for name in names}

    aug = _case("simple_augmented")
    for overrides in ([], ["duration_s=5", "nn.gamma1=50"]):
        flown = scenarios(["simple_baseline", "simple_augmented"], overrides)
        assert variants_flown_as_cases(aug, flown, overrides) == {"shipped": "simple_augmented",
                                                                  "nn_off": "simple_baseline"}
    wing = _case("flying_wing_600_augmented")
    flown = scenarios(["flying_wing_300_baseline", "flying_wing_600_augmented"], [])
    assert variants_flown_as_cases(wing, flown, [])["shipped"] == "flying_wing_600_augmented"
    assert "nn_off" not in variants_flown_as_cases(wing, flown, [])
    assert "nn_off" not in ablation_variants({"shipped": "a", "nn_off": "b"})
    assert "nn_off" in ablation_variants({"shipped": "a"})


def test_the_sign_smoothed_variant_is_the_shipped_run_exactly_when_k_z_is_0():
    """With K_z = 0 (the flight cases) Eq. (31) has no switching term, so the smoothed law is
    the shipped one; with K_z > 0 (the simple example) it is flown."""
    from bench.report.cases import case_scenario, variants_flown_as_cases
    for name, k_z_zero in (("flying_wing_300_augmented", True), ("simple_augmented", False)):
        for overrides in ([], ["nn.k_z=0.5"] if k_z_zero else ["nn.k_z=0"]):
            own = case_scenario(_case(name), overrides)
            as_cases = variants_flown_as_cases(_case(name), {name: own}, overrides)
            assert ("sign_smoothed" in as_cases) == (own.nn.k_z == 0), (name, overrides)
            assert as_cases.get("sign_smoothed", name) == name


def test_a_k_z_0_ablation_taken_from_the_shipped_run_is_the_one_bench_ablate_flies(tmp_path):
    """The report's row for sign_smoothed (the shipped run, K_z = 0) equals the flown one."""
    import json

    from bench.studies.ablation import ablate
    from bench.report.cases import (ablate_variant, ablation_variants, case_scenario, finish_ablation,
                                    run_case, variants_flown_as_cases)
    case, overrides = _case("flying_wing_300_augmented"), ["duration_s=4"]
    as_cases = variants_flown_as_cases(case, {case["name"]: case_scenario(case, overrides)}, overrides)
    assert as_cases == {"shipped": case["name"], "sign_smoothed": case["name"]}
    shipped = run_case(case, tmp_path, overrides, figures=())
    flown = [ablate_variant(case, overrides, v) for v in ablation_variants(as_cases)]
    reported = finish_ablation(case, overrides, {v: shipped for v in as_cases}, flown, tmp_path)
    alone = ablate(case["name"], overrides)
    assert json.loads(json.dumps(reported.as_dict())) == json.loads(json.dumps(alone.as_dict()))


def test_an_ablation_whose_baseline_case_failed_names_that_case(tmp_path):
    from bench.report.cases import CaseResult, finish_ablation
    aug = _case("simple_augmented")
    as_cases = {"shipped": CaseResult(aug, "ran"),
                "nn_off": CaseResult(_case("simple_baseline"), "failed", message="TrimFailure")}
    assert finish_ablation(aug, [], as_cases, [], tmp_path) == (
        "case simple_baseline (the nn_off variant) did not run: TrimFailure")


def test_verdicts_follow_the_numbers(tmp_path):
    """The same log gets a different verdict when the threshold moves past its number."""
    rep = reproduce(tmp_path, overrides=["duration_s=3"], cases=["simple_augmented"],
                    progress=lambda line: None)
    run = rep.results["simple_augmented"].run
    claim = next(c for c in load_paper()["claims"] if c["id"] == "simple_nn_tracks")
    measured, verdict = VERDICTS["tracks_within"](claim, {"simple_augmented": run})
    pct = float(re.search(r"error ([\d.e+-]+) %", measured).group(1))
    tight = {**claim, "criteria": {"limit_pct": pct / 4, "partial_pct": {"value": pct / 2, "reason": "x"}}}
    middle = {**claim, "criteria": {"limit_pct": pct / 2, "partial_pct": pct * 2}}
    loose = {**claim, "criteria": {"limit_pct": pct * 2, "partial_pct": pct * 4}}
    assert VERDICTS["tracks_within"](tight, {"simple_augmented": run})[1] == FAILS
    assert VERDICTS["tracks_within"](middle, {"simple_augmented": run})[1] == PARTIAL
    assert VERDICTS["tracks_within"](loose, {"simple_augmented": run})[1] == HOLDS


def test_a_case_without_its_scenario_file_is_reported_not_fatal(tmp_path):
    paper = load_paper(PAPER_FILE)
    paper["cases"] = [{"name": "simple_augmented", "scenario": "simple_augmented", "group": "simple"},
                      {"name": "ghost", "scenario": "no_such_scenario_here", "group": "simple"}]
    paper["comparisons"] = [{"name": "pair", "runs": ["ghost", "simple_augmented"]}]
    paper["figures"] = [{"number": 99, "caption": "ghost figure", "case": "ghost", "file": "ghost/response.png"}]
    paper["claims"] = [{"id": "ghost_claim", "kind": "tracks_within", "case": "ghost", "statement": "x",
                        "criteria": {"limit_pct": 1, "partial_pct": 2}}]
    paper_file = tmp_path / "claims.yaml"
    paper_file.write_text(yaml.safe_dump(paper))
    rep = reproduce(tmp_path / "out", overrides=["duration_s=1"], paper_file=paper_file,
                    progress=lambda line: None)
    assert rep.results["ghost"].status == "unavailable"
    assert rep.claims[0].verdict == UNAVAILABLE
    report = rep.report_path.read_text()
    assert report.count(UNAVAILABLE) >= 3  # case table, claim, figure
    assert rep.comparisons == []


@pytest.mark.parametrize("argv, message", [
    (["--cases", "no_such_case"], "no such case or group"),
    (["--cases", "simple", "--set", "nn.no_such_key=1"], "unknown key"),
])
def test_reproduce_bad_input_is_status_2(tmp_path, capsys, argv, message):
    assert main(["reproduce", "--out", str(tmp_path)] + argv) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "report.md").exists()


def test_help_has_examples(capsys):
    for command in ("compare", "reproduce"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        assert f"examples:\n  bench {command}" in capsys.readouterr().out


def test_cases_are_submitted_round_robin_over_their_plants():
    """On a cold cache each worker's first run compiles a different loop: the first jobs fly
    different plants; every case is submitted once, in paper order within its plant."""
    from bench.report.paper import load_paper, select_cases
    from bench.report.cases import case_scenario
    from bench.report.reproduce import interleaved_by_plant
    cases = select_cases(load_paper(), ["simple", "flight"])
    scenarios = {c["name"]: case_scenario(c, []) for c in cases}
    order = interleaved_by_plant(cases, scenarios)
    assert sorted(c["name"] for c in order) == sorted(c["name"] for c in cases)
    plant = {name: scenario.plant.type for name, scenario in scenarios.items()}
    assert plant[order[0]["name"]] != plant[order[1]["name"]]
    for kind in set(plant.values()):
        assert ([c["name"] for c in order if plant[c["name"]] == kind]
                == [c["name"] for c in cases if plant[c["name"]] == kind])


def test_a_case_result_crosses_between_processes_as_the_directory_its_run_wrote(tmp_path):
    """A worker hands back where the run's log is, not the log: the receiver reads the
    log.parquet and summary.json written there, and gets the same run."""
    import pickle

    import pandas as pd

    from bench.report.cases import ComparisonResult, run_case
    case = next(c for c in load_paper()["cases"] if c["name"] == "simple_augmented")
    res = run_case(case, tmp_path, ["duration_s=5"], set())
    data = pickle.dumps(res)
    assert len(data) < res.run.frame.memory_usage().sum() / 100      # the log is not in it
    back = pickle.loads(data)
    pd.testing.assert_frame_equal(back.run.frame, res.run.frame, check_exact=True)
    assert back.run.path == res.run.path and back.run.label == res.run.label
    assert back.run.summary["metrics"] == res.run.summary["metrics"]
    comp = pickle.loads(pickle.dumps(ComparisonResult({"name": "c"}, [res.run], [])))
    pd.testing.assert_frame_equal(comp.runs[0].frame, res.run.frame, check_exact=True)


def test_the_report_carries_the_recorded_robustness_with_its_commands(quick):
    """The delay margins and Monte Carlo departures change what the flight verdicts mean: the
    report carries each recorded number with the command that reproduces it."""
    import csv
    from bench.resources import DATA_DIR
    _, out = quick
    report = (out / "report.md").read_text()
    section = report.split("## Robustness", 1)[1].split("\n## ", 1)[0]
    with open(DATA_DIR / "investigation" / "delay_margin.csv", newline="") as f:
        delays = list(csv.DictReader(f))
    found = [r for r in delays if r["status"] == "found"]
    assert found
    for r in found:
        row = next(line for line in section.splitlines()
                   if line.startswith(f"| {r['speed_fps']} | {r['variant']} | {r['gamma'] or '-'}"))
        assert f"| {float(r['margin_ms']):g} |" in row
        assert f"`bench delay-margin flying_wing_{r['speed_fps']}_augmented" in row
    with open(DATA_DIR / "investigation" / "monte_carlo_600_summary.csv", newline="") as f:
        for r in csv.DictReader(f):
            assert f"| {r['variant']} | {r['draws']} | {r['departed']} | {float(r['p_departure']):.3f}" in section
    assert "bench sweep monte_carlo_600" in section
    # the shipped case's row is marked, and reproduced by the shipped scenario as it is
    from bench.config.scenario import load_scenario
    gamma = load_scenario("flying_wing_600_augmented")[0].nn.gamma1
    shipped = next(r for r in found if r["speed_fps"] == "600" and r["gamma"] and float(r["gamma"]) == gamma)
    row = next(line for line in section.splitlines() if line.startswith(f"| 600 | augmented | {shipped['gamma']} (shipped)"))
    assert row.endswith("| `bench delay-margin flying_wing_600_augmented` |")
    base = next(r for r in found if r["speed_fps"] == "600" and r["variant"] == "baseline")
    assert (f"keeps {float(shipped['margin_ms']):g} ms of the baseline's {float(base['margin_ms']):g} ms"
            in section)


def _table(section: str, header: str) -> dict[str, float]:
    lines = section.split(header, 1)[1].strip().splitlines()[1:]
    rows = {}
    for line in lines:
        if not line.startswith("|"):
            break
        label, value = [c.strip() for c in line.strip("|").split("|")]
        rows[label] = float(value)
    return rows


def test_the_time_table_keeps_the_wall_time_apart_from_the_work_summed_over_workers(tmp_path):
    rc = main(["reproduce", "--out", str(tmp_path / "r"), "--set", "duration_s=1",
               "--cases", "simple", "--workers", "2"])
    assert rc == 0
    section = (tmp_path / "r" / "report.md").read_text().split("## Where the time went", 1)[1]
    wall = _table(section, "| wall time | s |")
    work = _table(section, "| work | worker-s |")
    assert "simulation" in work and "simulation" not in wall
    total = wall["total, up to writing this report"]
    assert all(total >= v for v in wall.values())
    assert work["sum"] == pytest.approx(sum(v for k, v in work.items() if k != "sum"), abs=0.02)


def test_the_report_says_what_its_directory_holds_and_the_views_share_one_bokehjs(quick):
    """24 views each inlining 1.7 MB of BokehJS made most of reproduce/'s size that is not
    logs: the pages load one shared copy, and the report says what the directory takes."""
    _, out = quick
    views = sorted(out.rglob("view.html"))
    shared = list((out / "view_scripts").glob("bokeh-*.js"))
    assert len(views) >= 3 and len(shared) == 1
    for view in views:
        text = view.read_text()
        assert f'<script src="../view_scripts/{shared[0].name}"></script>' in text
        assert view.stat().st_size < shared[0].stat().st_size      # its data, not BokehJS again
    section = (out / "report.md").read_text().split("## What this directory holds", 1)[1].split("\n## ")[0]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if line.startswith("| ") and len(cells) == 3 and cells[1].isdigit():
            rows[cells[0].split(" (")[0]] = (int(cells[1]), float(cells[2]))
    logs = list(out.rglob("log.parquet"))
    assert rows["run logs"][0] == len(logs)
    assert rows["run logs"][1] == pytest.approx(sum(f.stat().st_size for f in logs) / 1e6, abs=0.05)
    assert rows["interactive views"][0] == len(views)
