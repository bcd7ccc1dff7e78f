"""The law x case table of bench reproduce (bench/report/laws.py): each cell is its run's
summary, the delay margins the recorded ones at each law's shipped rate."""

import csv

from bench.report.laws import DELAY_MARGIN_FILE, recorded_delay_margins, render_laws_table
from bench.report.paper import load_paper


def test_the_recorded_margins_are_those_of_the_shipped_rates():
    margins = recorded_delay_margins()
    with open(DELAY_MARGIN_FILE) as fh:
        rows = list(csv.DictReader(fh))
    mrac_600 = next(r for r in rows if r["law"] == "mrac" and r["speed_fps"] == "600"
                    and float(r["rate"]) == 10.0)
    assert margins[("mrac", 600)] == float(mrac_600["margin_ms"])
    l1_300 = next(r for r in rows if r["law"] == "l1" and r["speed_fps"] == "300" and r["rate"] == "inf")
    assert margins[("l1", 300)] == float(l1_300["margin_ms"])
    assert margins[("baseline", 600)] == float(mrac_600["baseline_margin_ms"])


def test_every_cell_is_its_run_and_a_missing_run_says_so():
    spec = {**load_paper()["sections"]["laws"]["table"], "heading": "Laws", "text": "t"}
    summaries = {"flying_wing_600_mrac": {
        "metrics": {"peak_tracking_error_pct": 36.8, "rms_tracking_error": 0.00302,
                    "peak_elevon_rate_deg_s": 2.54},
        "run": {"departed": True, "departure_time_s": 61.5}}}
    lines = render_laws_table(spec, summaries)
    row = next(line for line in lines if line.startswith("| flying wing 600 ft/s"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    margin = recorded_delay_margins()[("mrac", 600)]
    assert cells[3] == f"36.8 % / 0.00302 / 2.54 deg/s / **departs at 61.5 s** / {margin:.0f} ms"
    assert cells[1] == "not run"                      # the baseline's summary was not given
    assert lines[0] == "## Laws" and "| case | baseline | paper's NN | MRAC + projection | L1 |" in lines
