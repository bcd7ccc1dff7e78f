"""Requirements in signal temporal logic (STL), monitored by rtamt, with their robustness per run.

A requirements file (``scenarios/requirements/*.yaml``) maps each requirement's name to::

    alpha_band:
      description: "alpha stays within 1 deg of its reference model"
      formula: "always(abs(y - y_model) <= band_rad)"     # rtamt's STL, discrete time
      signals: [y, y_model]                               # log columns the formula reads
      constants: {band_rad: 0.01745}                      # a number, or plant.<key> of the run
      at: start                                           # or failure (see below)

The formula is rtamt's language (``always``, ``eventually[0s:5s]``, ``until``, ``abs``,
arithmetic, comparisons); no parser of ours reads it.  It is monitored in discrete time
(:class:`rtamt.StlDiscreteTimeSpecification`, sampled at the run's ``dt_s``): a bench log
is a fixed-step sequence of samples, exactly what that monitor takes, and its offline
evaluation is linear in the rows for the unbounded operators.  rtamt's dense-time
monitor interpolates the samples piecewise-linearly, which adds nothing for a fixed-step
log and costs far more.  Time bounds are in seconds (write the unit: ``[0s:5s]``).

Signals are log columns as they are (units in their names, ``docs/log_format.md``);
any arithmetic on them (``y - y_model``) is written in the formula, so there are no
derived signals.  A constant is a number, or a string ``plant.<dotted key>`` read from
the run's plant description (``summary.json`` ``plant``, e.g.
``plant.actuator.position_limit_deg``) so that a number the code defines is read,
not copied.

Robustness is the quantitative semantics of STL (Donzé & Maler 2010; Fainekos &
Pappas 2009): positive when the run satisfies the formula, negative when it violates
it, and its magnitude the margin in the units of the compared signals.  It is read at
the first sample (``at: start``), or at the first failure's start time (``at: failure``),
``after_s`` later if given.  A recovery requirement "within 5 s of the failure the error
enters the band and stays there" is ``eventually[0s:5s](always(phi))`` read at the
failure; since the robustness of ``always(phi)`` from a time on can only grow with that
time, it equals ``always(phi)`` read 5 s after the failure (``after_s: 5``), which rtamt
monitors in time linear in the rows, where its bounded ``eventually`` costs rows x window
(``benchmarks/stl_monitor.py``).  The failure
time comes from the scenario's ``failures: [{type: ..., start_s: ...}]`` (the
earliest ``start_s``), or is given to :func:`robustness` as ``t_failure_s``; a
requirement ``at: failure`` of a run without a failure has no robustness (None).
A requirement that reads past the run's end (read at ``after_s`` with its formula's bounds
ahead of that, or a bound longer than the run) is refused before the run flies
(:func:`check_duration`): it would be judged on no sample, and rtamt pads the trace to the
bound at a cost of the bound squared.
"""

from __future__ import annotations

import contextlib
import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Mapping, Sequence

import numpy as np
import pandas as pd
from pydantic import Field, ValidationError

from bench.config.base import StrictModel
from bench.config.file_kinds import wrong_kind
from bench.errors import ScenarioError
from bench.resources import SCENARIO_DIR
from bench.config.scenario import format_validation, load_yaml_mapping

#: Where the shipped requirements files live (``requirements: flight`` names ``flight.yaml`` there).
REQUIREMENTS_DIR = SCENARIO_DIR / "requirements"
#: The sampling period (s) formulas are parsed at when loaded, before a run's step is known;
#: that a time bound is a whole number of the run's own ``dt_s`` (rtamt refuses others) is
#: checked before the run flies (:func:`check_for_run`).
PARSE_PERIOD_S = 1e-4
#: The prefix of a constant read from the run's plant description.
PLANT_PREFIX = "plant."
#: Names rtamt's formulas may not use for a signal or constant (its keywords and ours).
_RESERVED = frozenset({"always", "eventually", "until", "since", "once", "historically", "next",
                       "prev", "abs", "sqrt", "exp", "pow", "rise", "fall", "and", "or", "not",
                       "implies", "iff", "xor", "true", "false", "time"})


# --------------------------------------------------------------------------- schema
class _RequirementEntry(StrictModel):
    description: str = ""
    formula: str = Field(min_length=1, description="rtamt STL text (discrete time, bounds in s)")
    signals: list[str] = Field(min_length=1, description="log columns the formula reads")
    constants: dict[str, float | str] = Field(default_factory=dict,
                                              description="a number, or plant.<dotted key>")
    at: Literal["start", "failure"] = "start"
    after_s: float = Field(0.0, ge=0, description="read this long after 'at', s")


class _RequirementsFile(StrictModel):
    description: str = ""
    requirements: dict[str, _RequirementEntry] = Field(min_length=1)


@dataclass(frozen=True)
class Requirement:
    """One STL requirement.

    Attributes
    ----------
    name : str
    formula : str
        rtamt's STL text; time bounds in seconds.
    signals : tuple of str
        The log columns it reads.
    constants : dict
        Name -> a number, or ``"plant.<dotted key>"`` read from the run's plant description.
    at : {"start", "failure"}
        Where its robustness is read: the first sample, or the first failure's start.
    after_s : float
        Read this long after ``at`` (s).
    description : str
    source : str
        The file it came from (named in every error about it).
    """

    name: str
    formula: str
    signals: tuple[str, ...]
    constants: Mapping[str, float | str] = field(default_factory=dict)
    at: str = "start"
    after_s: float = 0.0
    description: str = ""
    source: str = "<requirement>"

    @property
    def where(self) -> str:
        return f"{self.source}: requirement {self.name!r}"


# ------------------------------------------------------------------------- loading
def resolve_requirements_path(name: str | Path, relative_to: Path | None = None) -> Path:
    """A requirements file: as given, beside ``relative_to`` (a scenario file), or shipped by name."""
    p = Path(name)
    candidates = [p] if p.is_absolute() else (
        ([relative_to.parent / p] if relative_to is not None else []) + [p])
    candidates += [REQUIREMENTS_DIR / p, REQUIREMENTS_DIR / f"{p}.yaml"]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    shipped = ", ".join(sorted(f.stem for f in REQUIREMENTS_DIR.glob("*.yaml")))
    raise ScenarioError(f"{name}: no such requirements file (nor a shipped one in {REQUIREMENTS_DIR}: "
                        f"{shipped or 'none'})")


def load_requirements(path: str | Path, relative_to: Path | None = None) -> list[Requirement]:
    """Read and check a requirements file; every formula is parsed by rtamt here.

    Parameters
    ----------
    path : str or Path
        A file, or a shipped file's name (``flight``).
    relative_to : Path, optional
        The scenario file a relative ``path`` is beside.

    Raises
    ------
    bench.errors.ScenarioError
        Naming the file and the requirement: a bad key, a formula rtamt cannot parse, a
        formula reading a name that is neither a listed signal nor a constant.
    """
    resolved = resolve_requirements_path(path, relative_to).resolve()
    source = str(resolved)
    data = load_yaml_mapping(resolved)
    try:
        parsed = _RequirementsFile.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(wrong_kind(data, source, "requirements file")
                            or format_validation(exc, source)) from None
    out = []
    for name, entry in parsed.requirements.items():
        req = Requirement(name, entry.formula, tuple(entry.signals), dict(entry.constants), entry.at,
                          entry.after_s, entry.description, source)
        _check_names(req)
        _specification(req, dict.fromkeys(req.constants, 0.0), PARSE_PERIOD_S)   # parse errors, now
        out.append(req)
    return out


def _check_names(req: Requirement) -> None:
    names = list(req.signals) + list(req.constants)
    for n in names:
        if not n.isidentifier() or n.lower() in _RESERVED:
            raise ScenarioError(f"{req.where}: {n!r} cannot name a signal or constant "
                                "(a letter or _, then letters, digits, _; not an STL keyword)")
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ScenarioError(f"{req.where}: {dup} listed twice (signals and constants name distinct things)")
    for key, value in req.constants.items():
        if isinstance(value, str) and not (value.startswith(PLANT_PREFIX) and len(value) > len(PLANT_PREFIX)):
            raise ScenarioError(f"{req.where}: constant {key!r}: expected a number or "
                                f"'{PLANT_PREFIX}<key>' (the run's plant description), got {value!r}")


@contextlib.contextmanager
def _quiet_rtamt():
    """rtamt warns on the root logger of a name it declares implicitly; we refuse those ourselves."""
    previous = logging.root.manager.disable
    logging.disable(logging.WARNING)
    try:
        yield
    finally:
        logging.disable(previous)


def _specification(req: Requirement, constants: Mapping[str, float], dt_s: float):
    """The parsed rtamt discrete-time specification of ``req`` (signals declared as floats)."""
    import rtamt
    spec = rtamt.StlDiscreteTimeSpecification()
    spec.name = req.name
    for s in req.signals:
        spec.declare_var(s, "float")
    for c, value in constants.items():
        spec.declare_const(c, "float", repr(float(value)))
    spec.set_sampling_period(dt_s, "s", 0.1)
    spec.spec = req.formula
    with _quiet_rtamt():
        try:
            spec.parse()
        except KeyError as exc:     # rtamt's way of refusing a name it does not know
            raise ScenarioError(f"{req.where}: formula {req.formula!r} reads {exc.args[0]!r}, which is "
                                f"neither one of its signals {list(req.signals)} nor a constant "
                                f"{list(req.constants)}") from None
        except Exception as exc:    # rtamt's RTAMTException, or its parser's own errors: bad text
            text = " ".join(str(exc).replace("RTAMT Exception:", "").split())
            raise ScenarioError(f"{req.where}: formula {req.formula!r} is not valid STL for rtamt: "
                                f"{text}") from None
    for node in _nodes(spec.ast.specs[0] if spec.ast.specs else None):
        if hasattr(node, "begin") and hasattr(node, "end") and float(node.begin) * spec.ast.U[
                node.begin_unit or spec.ast.unit] > float(node.end) * spec.ast.U[node.end_unit or spec.ast.unit]:
            raise ScenarioError(f"{req.where}: formula {req.formula!r}: a time bound "
                                f"[{float(node.begin):g}{node.begin_unit}:{float(node.end):g}{node.end_unit}] starts after it "
                                f"ends; write [low:high] with low <= high")
    declared = set(req.signals) | set(constants)
    unknown = sorted(set(spec.var_object_dict) - declared - {spec.out_var})
    if unknown:
        raise ScenarioError(f"{req.where}: formula {req.formula!r} reads {unknown}, neither one of its "
                            f"signals {list(req.signals)} nor a constant {list(req.constants)}")
    return spec


def _nodes(node):
    """``node`` of an rtamt formula tree and every node below it (none for None)."""
    if node is not None:
        yield node
        for child in getattr(node, "children", ()):
            yield from _nodes(child)


# ---------------------------------------------------------------------- robustness
def check_signals(requirements: Sequence[Requirement], columns: Sequence[str]) -> None:
    """Raise :class:`ScenarioError` if a requirement reads a signal that is not a log column."""
    have = set(columns)
    for req in requirements:
        missing = [s for s in req.signals if s not in have]
        if missing:
            raise ScenarioError(f"{req.where}: signals {missing} are not columns of this run's log "
                                f"(it has {', '.join(columns)})")


def check_for_run(requirements: Sequence[Requirement], columns: Sequence[str],
                  plant_info: Mapping[str, Any], dt_s: float, duration_s: float | None = None) -> None:
    """Before a run flies: its log will have every signal, its plant every ``plant.`` constant,
    every formula's time bounds are whole numbers of its step ``dt_s`` (s) and, given the
    run's ``duration_s``, no requirement reads past the run's end (:func:`check_duration`; the
    failures' start from ``plant_info["failures"]``).

    Raises
    ------
    bench.errors.ScenarioError
        Naming the file, the requirement and what does not fit.
    """
    check_signals(requirements, columns)
    starts = [f["start_s"] for f in plant_info.get("failures", ()) if isinstance(f, Mapping)]
    for req in requirements:
        spec = _specification(req, constant_values(req, plant_info), dt_s)
        if duration_s is not None:      # first: rtamt's bounded operators cost their bound squared
            _check_reach(req, spec, dt_s, duration_s, min(starts, default=None))
        _evaluate(req, spec, {"time": [0.0, dt_s], **{s: [0.0, 0.0] for s in req.signals}})


#: rtamt's bounded future operators: read at t, they read the signal up to t + their bound.
_FUTURE_BOUNDED = ("TimedAlways", "TimedEventually", "TimedUntil")
#: rtamt's next-sample operators: one step ahead.
_NEXT = ("Next", "StrongNext")


def _reach(node, ast, dt_s: float) -> tuple[float, float]:
    """``(how far past the time it is read at the formula node reads, its largest time
    bound)``, s: nested future bounds add up (rtamt's own horizon), a past operator's
    (``once``, ``historically``, ``since``) reads back, and every bound counts as a length."""
    kids = [_reach(child, ast, dt_s) for child in getattr(node, "children", ())]
    ahead = max((k[0] for k in kids), default=0.0)
    largest = max((k[1] for k in kids), default=0.0)
    kind = type(node).__name__
    if kind.startswith("Timed") and hasattr(node, "end"):
        bound_s = float(node.end) * ast.U[node.end_unit or ast.unit] / ast.U["s"]
        largest = max(largest, bound_s)
        ahead += bound_s if kind in _FUTURE_BOUNDED else 0.0
    elif kind in _NEXT:
        ahead += dt_s
    return ahead, largest


def _check_reach(req: Requirement, spec, dt_s: float, duration_s: float,
                 t_failure_s: float | None) -> None:
    """Refuse ``req`` (its parsed ``spec``) if it reads past the run's end: its robustness is
    read at the start (or the first failure) plus ``after_s``, and its formula reads its
    bounds ahead of that.  rtamt pads a trace to a bound past its end, at a cost of the bound
    squared (500 s at 400 Hz: more than 300 s on a 1-s run), for a verdict of no sample."""
    if req.at == "failure" and t_failure_s is None:
        return                                    # no failure to read it at: no robustness
    t0, what = (0.0, "the start") if req.at == "start" else (t_failure_s, f"the first failure ({t_failure_s:g} s)")
    read_s = t0 + req.after_s
    ahead, largest = (_reach(spec.ast.specs[0], spec.ast, dt_s) if spec.ast.specs else (0.0, 0.0))
    slack = 1e-9 * max(1.0, duration_s)
    at = f"read at {read_s:g} s ({what}{f' + after_s {req.after_s:g} s' if req.after_s else ''})"
    if read_s + ahead > duration_s + slack:
        looks = f" and looking {ahead:g} s ahead (its time bounds), to {read_s + ahead:g} s," if ahead else ""
        raise ScenarioError(f"{req.where}: formula {req.formula!r} {at}{looks} reaches beyond the "
                            f"run's end, duration_s = {duration_s:g} s: no sample there to judge it by "
                            f"(shorten its bounds or after_s, or fly longer)")
    if largest > duration_s + slack:
        raise ScenarioError(f"{req.where}: formula {req.formula!r} has a time bound of {largest:g} s, "
                            f"longer than the run, duration_s = {duration_s:g} s (shorten it, or fly longer)")


def check_duration(requirements: Sequence[Requirement], duration_s: float,
                   t_failure_s: float | None = None, plant_info: Mapping[str, Any] | None = None) -> None:
    """Refuse, before a run flies, a requirement that reads past its end (``duration_s``, s):
    its ``after_s`` after the start (or after the first failure, at ``t_failure_s``), with the
    time bounds of its formula ahead of that, or a bound longer than the run.  A bound given
    by a ``plant.`` constant counts as 0 without ``plant_info``.

    Raises
    ------
    bench.errors.ScenarioError
        Naming the file, the requirement, how far it reads and ``duration_s``.
    """
    for req in requirements:
        values = (constant_values(req, plant_info) if plant_info is not None
                  else {k: (0.0 if isinstance(v, str) else float(v)) for k, v in req.constants.items()})
        _check_reach(req, _specification(req, values, PARSE_PERIOD_S), PARSE_PERIOD_S, duration_s,
                     t_failure_s)


def _evaluate(req: Requirement, spec, data: Mapping[str, list]) -> list:
    """rtamt's offline robustness ``[[time, value], ...]``; its refusals as ScenarioError."""
    with _quiet_rtamt():
        try:
            return spec.evaluate(dict(data))
        except Exception as exc:    # rtamt refuses the formula at this step (a bound off the step)
            text = " ".join(str(exc).replace("RTAMT Exception:", "").split())
            raise ScenarioError(f"{req.where}: formula {req.formula!r} cannot be monitored at a "
                                f"step of {data['time'][1] - data['time'][0]:g} s: {text}") from None


def constant_values(req: Requirement, plant_info: Mapping[str, Any] | None,
                    given: Mapping[str, float] | None = None) -> dict[str, float]:
    """The requirement's constants as numbers: given ones first, then numbers, then plant keys.

    Raises
    ------
    bench.errors.ScenarioError
        For a ``plant.<key>`` the run's plant description does not have (or is not a number).
    """
    out = {}
    for key, value in req.constants.items():
        if given and key in given:
            out[key] = float(given[key])
        elif not isinstance(value, str):
            out[key] = float(value)
        else:
            node: Any = plant_info if plant_info is not None else {}
            for part in value[len(PLANT_PREFIX):].split("."):
                node = node.get(part) if isinstance(node, Mapping) else None
            if isinstance(node, bool) or not isinstance(node, (int, float)):
                raise ScenarioError(f"{req.where}: constant {key!r} = {value!r}: the run's plant "
                                    f"description has no number there (its keys: "
                                    f"{sorted(plant_info or {})})")
            out[key] = float(node)
    return out


def failure_start_s(scenario: Mapping[str, Any]) -> float | None:
    """The earliest ``failures[].start_s`` of a scenario mapping (s), or None if it has none."""
    starts = [f.get("start_s") for f in scenario.get("failures") or [] if isinstance(f, Mapping)]
    starts = [float(s) for s in starts if isinstance(s, (int, float)) and not isinstance(s, bool)]
    return min(starts) if starts else None


def _frame_and_info(frame_or_run) -> tuple[pd.DataFrame, dict]:
    if isinstance(frame_or_run, (str, Path)):
        from bench.io.log import load_log
        frame_or_run = load_log(frame_or_run)
    frame = getattr(frame_or_run, "frame", frame_or_run)     # an Outcome, or a frame
    meta = frame.attrs.get("metadata") or {}
    return frame, meta


def requirement_robustness(req: Requirement, frame: pd.DataFrame, constants: Mapping[str, float],
                           t_at_s: float) -> float:
    """The robustness of ``req`` on ``frame`` read at time ``t_at_s`` (s; the sample at or after it;
    NaN if the log ends before it, e.g. a run that departed first).

    ``frame`` needs ``time_s`` on a fixed step and the requirement's signals.  The
    value is in the units of the signals the formula compares; +inf/-inf where rtamt
    gives them (a formula with nothing to compare).
    """
    t = frame["time_s"].to_numpy(dtype=float)
    if len(t) < 2:
        raise ScenarioError(f"{req.where}: a log of {len(t)} row(s) has no time step to monitor")
    dt_s = float(t[1] - t[0])
    spec = _specification(req, constants, dt_s)
    # rtamt's discrete time counts samples from 0 at its own period
    data = {"time": (np.arange(len(t)) * dt_s).tolist()}
    for s in req.signals:
        data[s] = frame[s].to_numpy(dtype=float).tolist()
    rob = _evaluate(req, spec, data)
    index = int(np.searchsorted(t, t_at_s - 1e-6 * dt_s))
    if index >= len(rob):
        return float("nan")
    return float(rob[index][1])


def robustness(requirements: Sequence[Requirement], frame_or_run, *,
               t_failure_s: float | None = None,
               constants: Mapping[str, float] | None = None) -> dict[str, float | None]:
    """Each requirement's robustness on one run.

    Parameters
    ----------
    requirements : sequence of Requirement
    frame_or_run : DataFrame, run directory or :class:`bench.flight.experiment.Outcome`
        A log (``time_s`` on a fixed step, the requirements' signals); its metadata, when
        it has it, gives the ``plant.<key>`` constants and the scenario's failures.
    t_failure_s : float, optional
        The failure's start (s) for ``at: failure`` requirements; default: the earliest
        ``failures[].start_s`` of the run's scenario.
    constants : mapping, optional
        Constant values (by name) that replace the file's, e.g. for a synthetic frame.

    Returns
    -------
    dict
        Requirement name -> robustness (> 0 satisfied, < 0 violated; units of the
        compared signals), or None for an ``at: failure`` requirement of a run with no failure.
    """
    frame, meta = _frame_and_info(frame_or_run)
    check_signals(requirements, list(frame.columns))
    if t_failure_s is None:
        t_failure_s = failure_start_s(meta.get("scenario") or {})
    t0 = float(frame["time_s"].iloc[0]) if len(frame) else 0.0
    out: dict[str, float | None] = {}
    for req in requirements:
        values = constant_values(req, meta.get("plant"), constants)
        if req.at == "failure" and t_failure_s is None:
            out[req.name] = None
            continue
        at = (t_failure_s if req.at == "failure" else t0) + req.after_s
        out[req.name] = requirement_robustness(req, frame, values, at)
    return out


def find_requirement(requirements: Sequence[Requirement], name: str) -> Requirement:
    """The requirement called ``name``; :class:`ScenarioError` naming the ones there are otherwise."""
    for req in requirements:
        if req.name == name:
            return req
    source = requirements[0].source if requirements else "the requirements"
    raise ScenarioError(f"{source}: no requirement {name!r} (it has "
                        f"{', '.join(r.name for r in requirements) or 'none'})")


def is_violated(value: float | None) -> bool:
    """Whether a robustness says the run violated its requirement (NaN counts as violated)."""
    return value is not None and not (value > 0)


def json_robustness(values: Mapping[str, float | None]) -> dict[str, float | None]:
    """Robustness values for ``summary.json``: floats, NaN and infinities too (how a
    non-finite number is written is the JSON writer's business), None where there is none."""
    return {k: (None if v is None else float(v)) for k, v in values.items()}
