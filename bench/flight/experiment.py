"""One scenario, end to end: load -> assemble -> run -> log + summary (+ figures).

This is the library entry point behind ``bench run`` (and later sweeps and the
paper reproduction)::

    from bench.flight.experiment import run_scenario
    outcome = run_scenario("simple_augmented", overrides={"nn.gamma1": 50})
    outcome.summary["metrics"]["peak_tracking_error_pct"]
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import pandas as pd

from bench.analysis.assumptions import theorem_assumptions
from bench.flight.build import assemble
from bench.flight.compile_notice import announce_compilation
from bench.errors import BenchInputError, ScenarioError, TrimError, UnflyableScenarioError, UntrimmableError
from bench.io.provenance import git_revision, package_versions
from bench.io.atomic_files import write_json
from bench.io.log import attach, result_frame, write_log
from bench.io.log import SUMMARY_FILE
from bench.io.log_units import column_units
from bench.analysis.metrics import run_metrics
from bench.io.outdir import publish_dir
from bench.sim.runner import RunResult, run_closed_loop
from bench.config.scenario import load_scenario, resolve_path


@dataclass
class Outcome:
    """What one scenario run produced (in memory; files only if ``out_dir`` was given)."""

    result: RunResult
    frame: pd.DataFrame
    summary: dict
    out_dir: Path | None = None


def assemble_named(scenario, path: Path | str):
    """:func:`bench.flight.build.assemble`, with the builders' ValueErrors named as the scenario's.

    Assembly is a function of the validated values alone (trim, linearise, design the
    gains), so a ValueError there (TrimError, LinAlgError, a wrong-length ``nn.q_diag``...)
    means these values cannot be flown: it becomes :class:`UnflyableScenarioError`
    (:class:`UntrimmableError` for a trim failure), exit status 2 in the CLI.  Anything
    else raised there is a bug and propagates as it is.

    A :class:`~bench.errors.BenchInputError` raised there (a controller that does not fit
    the plant, a linearised design plant that is not Hurwitz, an uncertainty setting the
    plant cannot take) is already worded for the user and names its key: it is passed on
    as one message, the scenario file in front unless it starts with it already, with no
    "cannot be flown" and no class name.
    """
    with named_as_unflyable(path):
        return assemble(scenario)


@contextlib.contextmanager
def named_as_unflyable(path: Path | str):
    """What :func:`assemble_named` does with the errors of assembly, for any code that builds a
    validated scenario's loop (``bench margins`` designs it too): a ValueError becomes
    :class:`UnflyableScenarioError` (:class:`UntrimmableError` for a trim failure) naming
    ``path``, a :class:`~bench.errors.BenchInputError` gets ``path`` in front."""
    try:
        yield
    except BenchInputError as exc:
        text = str(exc)
        raise UnflyableScenarioError(text if text.startswith(f"{path}: ") else f"{path}: {text}") from exc
    except ValueError as exc:
        untrimmable = isinstance(exc, TrimError)
        cls = UntrimmableError if untrimmable else UnflyableScenarioError
        what = "" if untrimmable or type(exc) is ValueError else f"{type(exc).__name__}: "
        raise cls(f"{path}: cannot be flown: {what}{exc}") from exc


def run_scenario(name: str | Path, overrides: Sequence[str] | Mapping[str, Any] = (),
                 out_dir: str | Path | None = None, plots: bool = True,
                 publish: bool = True, keep_interrupted: bool = False,
                 on_flight: Callable[[Any], None] | None = None) -> Outcome:
    """Run a scenario; write its log, summary and figures to ``out_dir`` if given.

    ``out_dir`` is checked and locked before anything is flown and published whole
    (:func:`bench.io.outdir.publish_dir`): it holds either the previous result or this
    one, never a mixture.  A run interrupted in flight (Ctrl-C, or SIGTERM in the CLI)
    writes nothing, unless ``keep_interrupted`` (``bench run``): it is then published
    like any run with what was flown, the rows written whole before the stop, its
    summary (``run.interrupted`` true, ``run.duration_flown_s``) and figures.  A run
    stopped before its first row raises KeyboardInterrupt, and one stopped again while
    its files are written leaves ``out_dir`` as it was.  With ``publish=False`` the files
    go straight into ``out_dir`` (for a caller that publishes a parent directory itself,
    such as ``bench reproduce``), and an interrupted run never writes there.
    ``on_flight`` is called with the validated :class:`~bench.config.scenario.Scenario`
    once it is assembled, as the flight starts (``bench run`` says so, and warns of a
    command that never moves: from then on Ctrl-C keeps what is flown).

    Raises
    ------
    bench.errors.ScenarioError
        For a scenario that does not validate (the message names file and key).
    bench.errors.UnflyableScenarioError
        For one that validates but cannot be built (e.g. :class:`UntrimmableError`).
    bench.errors.OutputDirError
        For an ``out_dir`` that cannot be written or that another process is writing.
    """
    path = resolve_path(name)
    scenario, resolved = load_scenario(path, overrides)
    requirements = _load_requirements(scenario, path)
    with contextlib.ExitStack() as stack:
        target = None
        if out_dir is not None and publish:
            pub = stack.enter_context(publish_dir(out_dir, kind="run"))
            target = pub.path
        elif out_dir is not None:
            target = Path(out_dir)
        keep = keep_interrupted and publish
        outcome = _fly(path, scenario, resolved, target, plots, keep_interrupted=keep, on_flight=on_flight,
                       requirements=requirements)
        if out_dir is not None:
            if not outcome.result.interrupted or keep:
                outcome.out_dir = Path(out_dir)
            elif publish:
                pub.discard()
    return outcome


def fly_whole(name: str | Path, overrides: Sequence[str] | Mapping[str, Any] = (), **kwargs) -> Outcome:
    """:func:`run_scenario` for a caller that measures the whole flight (a study's trial, a
    sweep's case, an ablation's variant, a search's candidate): a flight stopped by Ctrl-C
    or SIGTERM raises ``KeyboardInterrupt``, rather than returning the part flown, which
    such a caller would otherwise judge as the flight (the runner takes the interrupt to
    stop the flight, so it is not raised there).

    Raises
    ------
    KeyboardInterrupt
        For a flight stopped before its end; and what :func:`run_scenario` raises.
    """
    outcome = run_scenario(name, overrides, **kwargs)
    if outcome.result.interrupted:
        raise KeyboardInterrupt
    return outcome


def _load_requirements(scenario, path: Path) -> list:
    """The scenario's ``requirements:`` file (beside it, or shipped), loaded and parsed;
    [] if it has none.  :class:`ScenarioError` naming the scenario, the file and the
    requirement otherwise, before anything is built or flown."""
    if scenario.requirements is None:
        return []
    from bench.analysis.requirements import load_requirements
    try:
        return load_requirements(scenario.requirements, relative_to=path)
    except ScenarioError as exc:
        raise ScenarioError(f"{path}: key 'requirements': {exc}") from None


def _check_requirements(requirements: list, parts, dt_s: float, duration_s: float) -> None:
    """The requirements fit this run (:func:`bench.analysis.requirements.check_for_run`), before it flies."""
    if requirements:
        from bench.analysis.requirements import check_for_run
        from bench.sim.runner import log_columns
        check_for_run(requirements, log_columns(parts.plant, parts.controller), parts.plant.info(), dt_s,
                      duration_s)


def _fly(path: Path, scenario, resolved: dict, target: Path | None, plots: bool,
         keep_interrupted: bool = False, on_flight: Callable[[Any], None] | None = None,
         requirements: Sequence = ()) -> Outcome:
    parts = assemble_named(scenario, path)
    _check_requirements(list(requirements), parts, scenario.dt_s, scenario.duration_s)
    if on_flight is not None:
        on_flight(scenario)
    with announce_compilation():        # a loop's first run compiles for seconds: say so
        result = run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s)
    if result.interrupted and not len(result.data):
        raise KeyboardInterrupt          # stopped before a row was flown: as if before the flight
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
    meta["units"] = column_units(frame.columns, meta)   # every column's unit (bench/io/log_units.py)
    attach(frame, metadata=meta)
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
        "failures": plant_info.get("failures", []),     # each with its start_s and start_step
        "plant": plant_info,
    }
    if requirements:
        from bench.analysis.requirements import json_robustness, robustness
        summary["requirements"] = {"file": requirements[0].source,
                                   "robustness": json_robustness(robustness(requirements, frame))}
    attach(frame, summary=summary)
    outcome = Outcome(result, frame, summary)
    if target is not None and (keep_interrupted or not result.interrupted):
        target.mkdir(parents=True, exist_ok=True)
        write_log(target, frame, meta)
        if plots:
            from bench.figures.plots import write_run_figures
            write_run_figures(frame, target)
        write_json(target / SUMMARY_FILE, {**summary, "metadata": meta})   # last: the run is finished
    return outcome
