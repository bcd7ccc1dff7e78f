"""Worst-case search: the uncertainty case that minimises a requirement's robustness.

Falsification in the sense of S-TaLiRo and Breach: over a Monte Carlo file's
``random.ranges`` (``scenarios/sweeps/*.yaml``), an optimizer proposes cases, each is
flown as a full scenario run, and the robustness of one STL requirement
(:mod:`bench.analysis.requirements`) on its log is the objective to minimise.  The search stops
at the first case that violates the requirement (robustness <= 0) or when its run
budget is spent, and the case it found is written as a scenario file that
``bench run FILE`` flies again to the same robustness.

The optimizer is CMA-ES (``cma``, N. Hansen's reference implementation).  Why it and not
scipy's differential evolution or dual annealing: the objective is a black box that
costs a whole flight per value, is not smooth (departures, rounded delays, seeds
drawn as integers) and may be noisy in some keys (the turbulence and sensor seeds);
CMA-ES ranks its candidates rather than using their values, needs no gradient, and its
ask/tell interface lets the search stop after exactly the run that violated and count
its runs one by one.  Differential evolution spends 15 x d runs (165 here) on its first
population before it can stop, and dual annealing's local phase takes
finite-difference gradients of a non-smooth objective.

The search works on the unit cube: coordinate ``u_i`` in [0, 1] of key ``i`` becomes its
value through :func:`bench.studies.sweep.cases.draw_value`, the same map that turns a Monte Carlo
draw into scenario overrides (log-uniform, ``step`` and ``integer`` keys included), and
the overrides of a case are the sweep's ``set`` then those values, as for a sweep case.
A given seed gives the same candidates, so (runs being deterministic) the same search.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from bench.errors import BenchInputError, ScenarioError, SweepError
from bench.analysis.requirements import Requirement, find_requirement, is_violated, load_requirements, robustness
from bench.studies.sweep.cases import LoadedSweep, draw_value, load_sweep, varied_over

#: CMA-ES starts at the centre of the unit cube with this step size (a third of each range).
INITIAL_SIGMA = 0.3
#: The objective CMA-ES is told for a case that cannot be flown (it ranks, so only the order counts).
UNFLOWN_OBJECTIVE = 1e30
#: The file name of the found case in ``bench search --out``.
CASE_FILE = "worst_case.yaml"


@dataclass
class SearchRun:
    """One flown candidate: its varied values, the requirement's robustness and how it ended."""

    index: int
    params: dict[str, Any]
    robustness: float | None
    status: str                   # "ok", "departed", or "not_flown" (with ``error``)
    error: str | None = None


@dataclass
class SearchResult:
    """What :func:`search_worst_case` found.

    Attributes
    ----------
    sweep, variant, scenario : str
        The sweep file, its variant searched, and that variant's scenario file.
    requirement : Requirement
    requirements_file : str
    params : dict
        The varied keys' values of the case with the lowest robustness.
    overrides : dict
        Everything that flies it over the scenario: the sweep's ``set``, ``params``, ``extra``.
    robustness : float
        Its robustness (<= 0: the requirement is violated).
    runs_used : int
    violated : bool
    history : list of SearchRun
        Every run, in order.
    seed, budget : int
    """

    sweep: str
    variant: str
    scenario: str
    requirement: Requirement
    requirements_file: str
    params: dict[str, Any]
    overrides: dict[str, Any]
    robustness: float
    runs_used: int
    violated: bool
    history: list[SearchRun] = field(default_factory=list)
    seed: int = 0
    budget: int = 0

    def as_dict(self) -> dict:
        """Plain data for JSON (``search.json``)."""
        return {"sweep": self.sweep, "variant": self.variant, "scenario": self.scenario,
                "requirement": self.requirement.name, "formula": self.requirement.formula,
                "requirements_file": self.requirements_file, "seed": self.seed,
                "budget": self.budget, "runs_used": self.runs_used, "violated": self.violated,
                "robustness": self.robustness, "params": self.params, "overrides": self.overrides,
                "history": [vars(r) for r in self.history]}


def _random_spec(loaded: LoadedSweep):
    spec = loaded.sweep.random
    if spec is None:
        raise SweepError(f"{loaded.path}: the search needs a 'random' section with 'ranges' "
                         "(the uncertainty ranges of a Monte Carlo file)")
    return spec


def _variant_scenario(loaded: LoadedSweep, variant: str) -> Path:
    try:
        return loaded.scenario_paths[variant]
    except KeyError:
        raise SweepError(f"{loaded.path}: no variant {variant!r} in 'base' (it has "
                         f"{', '.join(loaded.scenario_paths)})") from None


def case_params(loaded: LoadedSweep, u: np.ndarray) -> dict[str, Any]:
    """The varied keys' values at the point ``u`` of the unit cube (one coordinate per range)."""
    spec = _random_spec(loaded)
    return {key: draw_value(spec, key, float(np.clip(x, 0.0, 1.0))) for key, x in zip(spec.ranges, u)}


def _objective(run: SearchRun) -> float:
    """What CMA-ES minimises: the robustness, or a large number for a case with none."""
    flown = run.robustness is not None and not math.isnan(run.robustness)
    return run.robustness if flown else UNFLOWN_OBJECTIVE


def _violates(run: SearchRun) -> bool:
    return _objective(run) != UNFLOWN_OBJECTIVE and is_violated(run.robustness)


def search_worst_case(sweep: str | Path | LoadedSweep, variant: str, requirement: str | Requirement,
                      budget: int, seed: int = 0, requirements_file: str | Path = "flight",
                      extra: Mapping[str, Any] | None = None,
                      progress: Callable[[SearchRun, SearchRun], None] | None = None) -> SearchResult:
    """Search the sweep's uncertainty ranges for the case of lowest robustness.

    Parameters
    ----------
    sweep : sweep file, shipped sweep name or :class:`LoadedSweep`
        A Monte Carlo file: its ``random.ranges`` (with ``log``, ``integer``, ``step``) are
        the search space; its ``set`` is applied to every case.
    variant : str
        The ``base`` variant to fly (``augmented``).
    requirement : str or Requirement
        A requirement's name in ``requirements_file``, or one already loaded.
    budget : int
        Most runs (>= 1).
    seed : int
        The optimizer's seed (>= 0).
    requirements_file : str or Path
        Where a named requirement is looked up (default: the shipped ``flight``).
    extra : mapping, optional
        Overrides applied after the case's (e.g. ``{"duration_s": 5}``).
    progress : callable, optional
        Called after each run with (this run, the best run so far).

    Returns
    -------
    SearchResult

    Raises
    ------
    bench.errors.ScenarioError
        For a budget < 1, a negative seed, an unknown variant or requirement, a sweep
        without ranges (an empty range is refused when the sweep file loads), an ``extra`` key
        that a range sets (:func:`bench.studies.sweep.cases.varied_over`), a requirement
        read past the run's end, or one that reads a signal the variant's log does not have.
    """
    import cma
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise ScenarioError(f"budget: expected a whole number of runs >= 1, got {budget!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ScenarioError(f"seed: expected an integer >= 0, got {seed!r}")
    loaded = sweep if isinstance(sweep, LoadedSweep) else load_sweep(sweep)
    spec = _random_spec(loaded)
    scenario = _variant_scenario(loaded, variant)
    if isinstance(requirement, str):
        requirement = find_requirement(load_requirements(requirements_file), requirement)
    base, extra = dict(loaded.sweep.fixed), dict(extra or {})
    for key, value in extra.items():     # it would replace every candidate's value, without a word
        searched = varied_over(key, loaded.sweep.varied_keys)
        if searched is not None:
            raise ScenarioError(f"{loaded.path}: key 'random.ranges.{searched}': searched over in every run, "
                                f"so {key} = {value!r}, which the search is told to set, would replace each "
                                f"candidate's value (the case reported would not be the one flown); leave "
                                f"it out of one of them")
    _check_failure_time(requirement, scenario, {**base, **extra})
    _check_duration(requirement, scenario, {**base, **extra})
    # cma reads seed 0 as "seed from the clock": shift so that every seed >= 0 is reproducible
    es = cma.CMAEvolutionStrategy(np.full(len(spec.ranges), 0.5), INITIAL_SIGMA,
                                  {"bounds": [0.0, 1.0], "seed": seed + 1, "verbose": -9})
    history: list[SearchRun] = []
    while len(history) < budget and not any(_violates(r) for r in history):
        candidates = es.ask()
        for u in candidates:
            run = _run_candidate(len(history), scenario, case_params(loaded, u), {**base},
                                 extra, requirement)
            history.append(run)
            if progress is not None:
                progress(run, min(history, key=_objective))
            if _violates(run) or len(history) >= budget:
                break
        else:
            es.tell(candidates, [_objective(r) for r in history[-len(candidates):]])
    best = min(history, key=_objective)
    value = float("nan") if best.robustness is None else best.robustness
    return SearchResult(str(loaded.path), variant, str(scenario), requirement, requirement.source,
                        best.params, {**base, **best.params, **extra}, value, len(history),
                        _violates(best), history, seed, budget)


def _check_failure_time(requirement: Requirement, scenario: Path, overrides: Mapping[str, Any]) -> None:
    """A recovery requirement (``at: failure``) needs a failure in the scenario to be read at."""
    from bench.analysis.requirements import failure_start_s
    from bench.config.scenario import apply_overrides, read_mapping
    if requirement.at == "failure" and failure_start_s(
            apply_overrides(read_mapping(scenario), overrides, str(scenario))) is None:
        raise ScenarioError(f"{requirement.where}: is read at the first failure's start, and "
                            f"{scenario.name} (with the sweep's set) has no failures[].start_s")


def _check_duration(requirement: Requirement, scenario: Path, overrides: Mapping[str, Any]) -> None:
    """The requirement is read within the run (:func:`bench.analysis.requirements.check_duration`):
    one read past its end would be judged on no sample, case after case."""
    from bench.analysis.requirements import check_duration, failure_start_s
    from bench.config.scenario import load_scenario
    flown, resolved = load_scenario(scenario, overrides)
    check_duration([requirement], flown.duration_s, failure_start_s(resolved))


def _run_candidate(index: int, scenario: Path, params: dict, base: dict, extra: dict,
                   requirement: Requirement) -> SearchRun:
    from bench.flight.experiment import fly_whole
    try:                               # a flight stopped by Ctrl-C raises KeyboardInterrupt
        outcome = fly_whole(scenario, {**base, **params, **extra}, plots=False)
    except BenchInputError as exc:     # this case cannot be flown (untrimmable, bad value): go on
        return SearchRun(index, params, None, "not_flown", str(exc))
    value = robustness([requirement], outcome.frame)[requirement.name]   # a missing signal raises
    return SearchRun(index, params, float("nan") if value is None else float(value),
                     "departed" if outcome.result.departed else "ok")


# --------------------------------------------------------------------------- the case file
def _nested(overrides: Mapping[str, Any]) -> dict:
    out: dict = {}
    for dotted, value in overrides.items():
        node = out
        *parents, last = dotted.split(".")
        for k in parents:
            node = node.setdefault(k, {})
        node[last] = value.tolist() if isinstance(value, np.ndarray) else value
    return out


def case_scenario_text(result: SearchResult) -> str:
    """The found case as a scenario file: ``extends`` its scenario, sets its overrides and
    its requirements, and says in a comment what the search found."""
    import yaml
    verdict = "violates" if result.violated else "does not violate"
    header = (f"# Worst case found by bench search ({result.sweep}, variant {result.variant!r}, seed "
              f"{result.seed}):\n# it {verdict} requirement {result.requirement.name!r} "
              f"({result.requirement.formula}) with robustness {result.robustness!r}\n"
              f"# after {result.runs_used} of {result.budget} runs. `bench run` on this file flies it again.\n")
    body = {"description": f"worst case of {result.requirement.name} for {Path(result.scenario).stem} "
                           f"(bench search, seed {result.seed})",
            "extends": str(Path(result.scenario).resolve()),
            "requirements": str(Path(result.requirements_file).resolve()),
            **_nested(result.overrides)}
    return header + yaml.safe_dump(body, sort_keys=False, default_flow_style=None)


def write_case_scenario(result: SearchResult, path: str | Path) -> Path:
    """Write the found case as a scenario YAML (atomically); ``bench run PATH`` flies it again."""
    from bench.io.atomic_files import atomic_write_text
    path = Path(path)
    atomic_write_text(path, case_scenario_text(result))
    return path
