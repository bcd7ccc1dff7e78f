"""One scenario, end to end: load -> assemble -> run -> log + summary (+ figures).

This is the library entry point behind ``bench run`` (and later sweeps and the
paper reproduction)::

    from bench.experiment import run_scenario
    outcome = run_scenario("simple_augmented", overrides={"nn.gamma1": 50})
    outcome.summary["metrics"]["peak_tracking_error_pct"]
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import pandas as pd

from bench.assumptions import theorem_assumptions
from bench.build import assemble
from bench.log import git_revision, package_versions, result_frame, write_json, write_log
from bench.log import SUMMARY_FILE
from bench.metrics import run_metrics
from bench.runner import RunResult, run_closed_loop
from bench.scenario import load_scenario, resolve_path


@dataclass
class Outcome:
    """What one scenario run produced (in memory; files only if ``out_dir`` was given)."""

    result: RunResult
    frame: pd.DataFrame
    summary: dict
    out_dir: Path | None = None


def run_scenario(name: str | Path, overrides: Sequence[str] | Mapping[str, Any] = (),
                 out_dir: str | Path | None = None, plots: bool = True) -> Outcome:
    """Run a scenario; write its log, summary and figures to ``out_dir`` if given.

    Raises
    ------
    bench.scenario.ScenarioError
        For a scenario that does not validate (the message names file and key).
    """
    path = resolve_path(name)
    scenario, resolved = load_scenario(path, overrides)
    parts = assemble(scenario)
    result = run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s)
    plant_info = parts.plant.info()
    plant = parts.plant
    outputs = [{"label": label, "display_label": shown, "display_scale": scale}
               for label, (shown, scale) in zip(plant.output_labels, plant.output_display)]
    meta = {
        "scenario_name": path.stem,
        "scenario_file": str(path),
        "scenario": resolved,
        "dt_s": scenario.dt_s,
        "outputs": outputs,
        # The first output again under the names the figures read (y of a k = 1 log).
        "output_label": outputs[0]["label"],
        "output_display": {"label": outputs[0]["display_label"], "scale": outputs[0]["display_scale"]},
        "control_label": parts.controller.control_label,
        "z_labels": parts.controller.z_labels,
        "paper_figures": scenario.paper_figures,
        "plant": plant_info,
        "versions": package_versions(),
        "git_revision": git_revision(),
    }
    frame = result_frame(result)
    frame.attrs["metadata"] = meta
    summary = {
        "scenario_name": path.stem,
        "description": scenario.description,
        "run": {
            "departed": result.departed,
            "departure_time_s": result.departure_time_s,
            "departure_reason": result.departure_reason,
            "interrupted": result.interrupted,
            "duration_flown_s": float(result.data[-1, 0]) if len(result.data) else 0.0,
            "steps": int(len(result.data)),
            "wall_time_s": result.wall_time_s,
        },
        "metrics": run_metrics(frame, scenario.dt_s),
        "design": parts.design,
        "assumptions": theorem_assumptions(scenario, parts, frame),
        "plant": plant_info,
    }
    frame.attrs["summary"] = summary
    outcome = Outcome(result, frame, summary)
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / SUMMARY_FILE).unlink(missing_ok=True)   # the directory is unfinished until it returns
        write_log(out, frame, meta)
        if plots:
            from bench.plots import write_run_figures
            write_run_figures(frame, out)
        write_json(out / SUMMARY_FILE, {**summary, "metadata": meta})
        outcome.out_dir = out
    return outcome
