"""The law x case table of ``bench reproduce``: each adaptive law beside the baseline and the
paper's NN, on the cases every law flies.

The table's rows and the run of each law in each row are data (``laws:`` in
``data/paper_claims.yaml``); the numbers come from the runs' summaries, and the delay
margins, which a reproduction does not fly (each is a bisection of about ten runs), from the
recorded ``data/investigation/laws_delay_margin.csv`` with the command that reproduces them.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path
from typing import Mapping

from bench.resources import DATA_DIR

#: The recorded delay margins (scripts/laws_delay_margin.py).
DELAY_MARGIN_FILE = DATA_DIR / "investigation" / "laws_delay_margin.csv"
#: The shipped rate of each law in that file (its scenarios' own).
SHIPPED_RATE = {"sharma_calise_nn": 10.0, "mrac": 10.0, "l1": math.inf}


def recorded_delay_margins(path: Path = DELAY_MARGIN_FILE) -> dict:
    """``{(law, speed_fps): margin_ms}`` at each law's shipped rate, and ``("baseline",
    speed_fps)``; empty when the file is missing."""
    if not path.exists():
        return {}
    out = {}
    with open(path) as fh:
        for row in csv.DictReader(fh):
            speed = int(row["speed_fps"])
            out[("baseline", speed)] = float(row["baseline_margin_ms"])
            if float(row["rate"]) == SHIPPED_RATE.get(row["law"]):
                out[(row["law"], speed)] = float(row["margin_ms"])
    return out


def _cell(summary: Mapping | None, margin_ms: float | None) -> str:
    if not summary:
        return "not run"
    m, run = summary.get("metrics", {}), summary.get("run", {})
    text = f"{m.get('peak_tracking_error_pct', float('nan')):.3g} % / {m.get('rms_tracking_error', float('nan')):.3g}"
    elevon = m.get("peak_elevon_rate_deg_s")
    rate = m.get("peak_u_rate_per_s")
    if elevon is not None and math.isfinite(elevon):
        text += f" / {elevon:.3g} deg/s"
    elif rate is not None and math.isfinite(rate):
        text += f" / {rate:.3g} /s"
    if run.get("departed"):
        text += f" / **departs at {run.get('departure_time_s', float('nan')):.3g} s**"
    if margin_ms is not None:
        text += f" / {margin_ms:.0f} ms"
    return text


def render_laws_table(spec: Mapping, summaries: Mapping[str, Mapping]) -> list[str]:
    """Markdown lines of the law x case table.

    Parameters
    ----------
    spec : the ``laws:`` section: ``heading``, ``text``, ``columns`` (law -> column title),
        ``rows`` (each ``{name, speed_fps (optional), runs: {law: case name}}``)
    summaries : case name -> its ``summary.json`` (missing: the case did not run)
    """
    margins = recorded_delay_margins()
    columns = spec["columns"]
    lines = [f"## {spec['heading']}", "", spec["text"].strip(), "",
             "Each cell: peak |y - y_model| in % of the peak of y_model / rms |y - y_model| "
             "(output units) / peak control rate (the elevon's, deg/s, on an aircraft; else "
             "u's, its unit per s)" +
             (" / time-delay margin (recorded)" if margins else "") + ".", "",
             "| case | " + " | ".join(columns.values()) + " |",
             "|---|" + "---|" * len(columns)]
    for row in spec["rows"]:
        cells = []
        for law in columns:
            case = row["runs"].get(law)
            margin = margins.get((law, row["speed_fps"])) if "speed_fps" in row else None
            cells.append("—" if case is None else _cell(summaries.get(case), margin))
        lines.append(f"| {row['name']} | " + " | ".join(cells) + " |")
    if margins:
        lines += ["", "Delay margins: `python scripts/laws_delay_margin.py` (recorded in "
                  "`data/investigation/laws_delay_margin.csv`; one point: `bench delay-margin "
                  "flying_wing_600_mrac`); the trade against adaptation rate is in "
                  "`data/flight_investigation.md`."]
    return lines + [""]
