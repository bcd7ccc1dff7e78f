"""Time-delay margin of a scenario's closed loop: bisection on the transport delay, and the
linear prediction for the baseline beside it.

The margin is the largest transport delay in the control path
(``uncertainty.transport_delay_s``, :mod:`bench.sim.uncertainty`) with which the whole scenario
flies **without departing and within the tracking bound**: the peak model-following error
``|y - y_model|`` below :data:`TRACKING_BOUND_PCT` % of the peak ``|y_model|`` (strictly: a
plant the delayed command never reaches within the run errs by exactly 100 %).

Why that bound: departure alone misses the loops that a delay turns into a sustained
oscillation which the rate and position limits keep inside the envelope; an error as large
as the commanded response itself means the loop no longer follows the command at all (it
moves as much about the command as with it).  A smaller bound would call the shipped
600-ft/s baseline (45 % without any delay) almost marginal, which it is not in the
stability sense that a delay margin measures.  ``--bound-pct`` changes it.

Resolution: delays are whole steps.  The bisection runs on the number of steps ``n`` at a
step ``dt`` no coarser than the tolerance (1 ms): a scenario whose ``dt_s`` is coarser
(the flight cases, 2.5 ms) is flown at ``dt_s = tolerance`` (its controller sampled at
1 kHz instead of 400 Hz: the zero-order hold's own delay, dt/2, shrinks from 1.25 to
0.5 ms, less than the tolerance), unless ``native_dt`` keeps its step; then the bracket
is reported in that step.  The result is ``[n_pass dt, (n_pass + 1) dt]``: the largest
delay that passed and the smallest that failed; the bisection assumes (as every delay
margin does) that a loop that fails at some delay fails at all larger ones.

Linear prediction (baseline only, python-control): the loop broken at the plant input
the delay acts on, ``L = -P K`` with ``P`` the plant's linearisation at the scenario's
trim point (the flying wing: the Eq. (41) short period at the flight condition in series
with the linear actuator; a polynomial plant: its degree-one terms) and ``K`` the nominal
controller from ``x`` to the plant input (its plant-input map included).  For each gain
crossover ``w_i`` with phase margin ``PM_i``, ``PM_i / w_i`` is the delay that brings the
phase there to -180 deg; the delay margin is the smallest.  The sampled loop's zero-order
hold already costs about ``dt/2``, so ``continuous - dt/2`` is the prediction to compare.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable, Mapping, Sequence

import numpy as np

from bench.studies.notices import Warn, warn_idle_commands, warn_on_stderr

if TYPE_CHECKING:   # bench.config.scenario is imported where it is used: `bench --help` reads this module's defaults
    from bench.config.scenario import Scenario

#: Peak model-following error allowed, % of the peak of y_model (reasons in the module docstring).
TRACKING_BOUND_PCT = 100.0
#: Resolution of the bisection, s.
TOLERANCE_S = 1e-3
#: The search stops (margin reported as "above") past this delay, s.
MAX_DELAY_S = 1.0
#: The variants of a scenario whose margins are found: no adaptive law, and the scenario's
#: own law (the paper's NN when the scenario enables none).
VARIANTS = ("baseline", "augmented")


def variant_overrides(name: str, scenario: "Scenario") -> dict:
    """The overrides that fly variant ``name`` of ``scenario``."""
    from bench.config.scenario import ADAPTIVE_SECTIONS
    if name == "baseline":
        return {f"{section}.enabled": False for section in ADAPTIVE_SECTIONS}
    return {} if scenario.adaptive is not None else {"nn.enabled": True}


def variant_law(name: str, scenario: "Scenario") -> str:
    """What variant ``name`` of ``scenario`` flies (:func:`variant_overrides`), for reports."""
    if name == "baseline":
        return "no adaptive law"
    if scenario.adaptive is not None:
        return f"the scenario's {scenario.adaptive.section} law"
    return "the nn law, switched on for this study (the scenario enables none)"


def variant_lines(result: Mapping) -> list[str]:
    """One line per variant saying what it flies (a result's ``variant_laws``)."""
    return [f"  {name:<10} = {law}" for name, law in (result.get("variant_laws") or {}).items()]


@dataclass
class Trial:
    """One run at one delay."""

    delay_steps: int
    delay_s: float
    passed: bool
    departed: bool
    departure_time_s: float | None
    peak_tracking_error_pct: float
    rms_tracking_error: float
    #: the adaptive law's design checks that fail in this run
    #: (:func:`bench.analysis.assumptions.failing_design_checks`)
    failing_design_checks: list[str] = field(default_factory=list)


@dataclass
class VariantMargin:
    """The delay margin of one variant.

    ``status``: ``found`` (``margin_s`` passed, ``first_failing_s`` failed),
    ``fails_without_delay`` (margin 0: the undelayed loop already fails),
    ``above_max`` (``margin_s`` is the largest delay tried and it still passed), or
    ``cannot_be_judged`` (margin NaN: the undelayed run stayed in the envelope with a
    tracking error in % of peak ``|y_model|`` that is no number, :func:`judged`).
    """

    variant: str
    status: str
    margin_s: float
    first_failing_s: float | None
    margin_steps: int
    trials: list[Trial] = field(default_factory=list)


def passes_bound(summary: Mapping, bound_pct: float) -> bool:
    """Whether a run flew: no departure and peak ``|y - y_model|`` below ``bound_pct`` % of
    peak ``|y_model|`` (the criterion of every nonlinear margin of the bench).  Strictly below:
    an output that never moves errs by exactly 100 % of ``y_model``, which a delay longer than
    the run's time after its command gives, and is no loop that flies."""
    m = summary["metrics"]
    err = m["peak_tracking_error_pct"]
    return (not summary["run"]["departed"]) and math.isfinite(err) and err < bound_pct


def judged(departed: bool, peak_tracking_error_pct: float) -> bool:
    """Whether a run can be judged by :func:`passes_bound`: it departed, or its tracking error
    in % of peak ``|y_model|`` is a number (NaN when ``y_model`` never leaves 0: a command
    that never moves in the run)."""
    return bool(departed) or math.isfinite(peak_tracking_error_pct)


#: The status of a margin whose reference run (no delay, unity gain) cannot be judged.
NOT_JUDGED = "cannot_be_judged"
#: What that status says, in a report.
NOT_JUDGED_TEXT = ("cannot be judged (the reference run's peak |y - y_model| in % of peak |y_model| "
                   "is no number: y_model never moves)")


def check_positive(option: str, value: float, unit: str) -> None:
    """Refuse a bisection setting that is not a positive finite number (exit 2, naming it)."""
    from bench.errors import ScenarioError
    if not (value > 0 and math.isfinite(value)):
        raise ScenarioError(f"{option} must be a positive number of {unit}, got {value}")


def fly_summary(scenario: str | Path, overrides: Mapping[str, Any]) -> dict:
    """Fly the scenario with ``overrides`` (no figures, no output directory) and return its
    summary; a flight stopped by Ctrl-C raises ``KeyboardInterrupt`` (a margin found from a
    partial flight would be wrong)."""
    from bench.flight.experiment import fly_whole
    return fly_whole(scenario, overrides, plots=False).summary


def fly(scenario: str | Path, overrides: Mapping[str, Any], delay_steps: int, dt_s: float,
        bound_pct: float = TRACKING_BOUND_PCT, own_delay_s: float = 0.0) -> Trial:
    """Fly the scenario with ``delay_steps`` steps of ``dt_s`` of transport delay on top of its
    own ``uncertainty.transport_delay_s`` (``own_delay_s``): the margin is the scenario's."""
    from bench.analysis.assumptions import failing_design_checks
    delay_s = delay_steps * dt_s
    s = fly_summary(scenario, {**overrides, "dt_s": dt_s,
                               "uncertainty.transport_delay_s": own_delay_s + delay_s})
    return Trial(delay_steps, delay_s, passes_bound(s, bound_pct), bool(s["run"]["departed"]),
                 s["run"]["departure_time_s"], float(s["metrics"]["peak_tracking_error_pct"]),
                 float(s["metrics"]["rms_tracking_error"]), failing_design_checks(s["design"]))


def bisect_steps(passes: Callable[[int], bool], guess: int, n_max: int) -> tuple[int, int | None]:
    """``(n_pass, n_fail)`` with ``n_fail = n_pass + 1``: the largest passing and smallest
    failing whole number of steps (``n_fail`` None when ``n_max`` still passes; ``n_pass``
    -1 when 0 fails).  Brackets from ``guess`` by doubling, then bisects."""
    if not passes(0):
        return -1, 0
    lo, hi = 0, None
    n = max(1, min(guess, n_max))
    while hi is None:
        if passes(n):
            lo = n
            if n >= n_max:
                return lo, None
            n = min(2 * n, n_max)
        else:
            hi = n
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if passes(mid):
            lo = mid
        else:
            hi = mid
    return lo, hi


def variant_margin(scenario: str | Path, variant: str, overrides: Mapping[str, Any], dt_s: float,
                   guess_s: float | None = None, max_delay_s: float = MAX_DELAY_S,
                   bound_pct: float = TRACKING_BOUND_PCT,
                   on_trial: Callable[[str, Trial], None] | None = None,
                   own_delay_s: float = 0.0) -> VariantMargin:
    """Bisect the transport delay of one variant in whole steps of ``dt_s``, added to the
    scenario's own (``own_delay_s``)."""
    trials: dict[int, Trial] = {}

    def passes(n: int) -> bool:
        if n not in trials:
            trials[n] = fly(scenario, overrides, n, dt_s, bound_pct, own_delay_s)
            if on_trial is not None:
                on_trial(variant, trials[n])
        return trials[n].passed

    guess = max(1, int(round((guess_s if guess_s and guess_s > 0 else 0.05) / dt_s)))
    n_pass, n_fail = bisect_steps(passes, guess, max(1, int(math.floor(max_delay_s / dt_s + 1e-9))))
    ordered = [trials[n] for n in sorted(trials)]
    if n_pass < 0 and not judged(trials[0].departed, trials[0].peak_tracking_error_pct):
        return VariantMargin(variant, NOT_JUDGED, float("nan"), None, 0, ordered)
    if n_pass < 0:
        return VariantMargin(variant, "fails_without_delay", 0.0, 0.0, 0, ordered)
    if n_fail is None:
        return VariantMargin(variant, "above_max", n_pass * dt_s, None, n_pass, ordered)
    return VariantMargin(variant, "found", n_pass * dt_s, n_fail * dt_s, n_pass, ordered)


# --------------------------------------------------------------------- linear prediction
def plant_lti(parts):
    """The plant's linearisation from its input to ``x`` (python-control), the scenario's
    ``uncertainty.input_gain`` in front of it as flown, or None if unknown."""
    P = _plant_alone_lti(parts)
    k = parts.scenario.uncertainty.input_gain
    return P if P is None or k == 1.0 else P * k


def _plant_alone_lti(parts):
    import control
    plant = getattr(parts.plant, "inner", parts.plant)
    if hasattr(plant, "model") and hasattr(plant.model, "linearisation"):    # a polynomial plant
        A, B = plant.model.linearisation()
        return control.ss(A, B, np.eye(A.shape[0]), np.zeros((A.shape[0], B.shape[1])))
    config = getattr(plant, "config", None)      # a JSBSim aircraft's mapping (the wing's too)
    if config is not None and config.measures_short_period():
        from bench.flight.build import actuator_mode, flight_condition_derivatives
        from bench.analysis.flight_analysis import actuator_model, short_period_plant
        mode = actuator_mode(plant)
        if mode is None:
            return None
        d = flight_condition_derivatives(parts.scenario.plant, plant.speed_fps, plant.altitude_ft)
        return control.series(actuator_model(*mode), short_period_plant(d))
    return None


def controller_lti(controller):
    """The nominal controller from ``x`` to the plant input, command held at 0 (python-control);
    the sign is the controller's own (the loop closes with positive feedback)."""
    import control
    nom = controller.nominal
    M = np.vstack([nom.C2, -nom.C1])                  # v = [y_xi, y_c - y_phi] with y_c = 0
    n = nom.C1.shape[1]
    K = (control.ss([], [], [], nom.Dc @ M) if nom.n_states == 0
         else control.ss(nom.A_c, nom.B_c @ M, nom.Cc, nom.Dc @ M))
    pim = getattr(controller, "plant_input", None)
    if pim is not None:
        K = control.parallel(control.series(K, control.ss([], [], [], pim.G_u)),
                             control.ss([], [], [], np.asarray(pim.G_x).reshape(-1, n)))
    return K


def linear_delay_margin(L) -> dict:
    """Delay margin of a SISO return ratio ``L`` (negative feedback): min over gain crossovers
    of ``PM_i / w_i``.  Plain data; None entries where there is no crossover."""
    import control
    from bench.analysis.flight_analysis import stability_margins
    _, pm, _, w_gc = stability_margins(L, returnall=True)
    pm, w_gc = np.atleast_1d(pm), np.atleast_1d(w_gc)
    candidates = [(math.radians(p % 360.0) / w, p, w) for p, w in zip(pm, w_gc)
                  if np.isfinite(p) and np.isfinite(w) and w > 0]
    closed = control.feedback(L, 1)
    stable = bool(np.max(control.poles(closed).real) < 0)
    if not candidates:
        return {"delay_margin_s": None, "phase_margin_deg": None, "crossover_rad_s": None,
                "linear_closed_loop_stable": stable}
    if not stable:   # no delay margin: the undelayed linear loop is already unstable
        return {"delay_margin_s": 0.0, "phase_margin_deg": float(min(pm)), "crossover_rad_s": None,
                "linear_closed_loop_stable": stable}
    dm, p, w = min(candidates)
    return {"delay_margin_s": float(dm), "phase_margin_deg": float(p), "crossover_rad_s": float(w),
            "linear_closed_loop_stable": stable}


def baseline_return_ratio(scenario: Scenario, source: str | Path = "scenario"):
    """``L = -P K`` of the scenario's nominal loop broken at the plant input (SISO,
    negative-feedback convention), or None when the plant has no linearisation here or the
    loop is not single-input.  ``source`` names the scenario in the error of one that
    cannot be built (:func:`bench.flight.experiment.assemble_named`)."""
    import control
    from bench.flight.experiment import assemble_named
    parts = assemble_named(scenario, source)
    P = plant_lti(parts)
    if P is None or getattr(parts.controller, "nominal", None) is None:
        return None
    L = -control.series(P, controller_lti(parts.controller))
    return L if L.ninputs == 1 and L.noutputs == 1 else None


def linear_prediction(scenario: Scenario, dt_s: float, source: str | Path = "scenario") -> dict | None:
    """The baseline's linear delay margin with the loop broken at the plant input: what the
    loop tolerates beyond the scenario's own ``uncertainty.transport_delay_s`` (0 when that
    already exceeds it)."""
    L = baseline_return_ratio(scenario, source)
    if L is None:
        return None
    out = linear_delay_margin(L)
    own = scenario.uncertainty.transport_delay_s
    if own and out["delay_margin_s"] is not None:
        out["delay_margin_s"] = max(0.0, out["delay_margin_s"] - own)
    dm = out["delay_margin_s"]
    out["delay_margin_minus_zoh_s"] = None if dm is None else dm - dt_s / 2
    out["dt_s"] = dt_s
    return out


# ------------------------------------------------------------------------------ driver
def delay_margins(scenario: str | Path, overrides: Mapping[str, Any] | Sequence[str] = (),
                  tolerance_s: float = TOLERANCE_S, native_dt: bool = False,
                  max_delay_s: float = MAX_DELAY_S, bound_pct: float = TRACKING_BOUND_PCT,
                  variants: Sequence[str] = VARIANTS,
                  on_trial: Callable[[str, Trial], None] | None = None,
                  warn: Warn = warn_on_stderr) -> dict:
    """Delay margins of a scenario's baseline and augmented variants, and the linear prediction.

    ``warn`` is told, before anything flies, of each command that never moves in the run
    (:func:`bench.studies.notices.warn_idle_commands`; its margins cannot be judged).

    Returns
    -------
    dict
        Plain data: ``scenario``, ``dt_s`` (the step the bisection flew), ``scenario_dt_s``,
        ``tracking_bound_pct``, ``linear`` (prediction for the baseline, or None),
        ``variants`` (``{name: VariantMargin as dict}``).

    Raises
    ------
    bench.errors.ScenarioError
        For a scenario that does not validate.
    """
    from bench.errors import ScenarioError
    from bench.config.scenario import load_scenario, resolve_path
    check_positive("--tolerance-s", tolerance_s, "seconds")
    check_positive("--max-delay-s", max_delay_s, "seconds")
    check_positive("--bound-pct", bound_pct, "per cent")
    path = resolve_path(scenario)
    overrides = override_mapping(path, overrides)
    base, _ = load_scenario(path, overrides)
    warn_idle_commands(base, warn)
    dt_s = base.dt_s if native_dt or base.dt_s <= tolerance_s * (1 + 1e-9) else tolerance_s
    if int(round(base.duration_s / dt_s)) * dt_s - base.duration_s > 1e-9:
        raise ScenarioError(f"{path}: duration_s {base.duration_s:g} is not a whole number of "
                            f"steps of {dt_s:g} s")
    own_delay_s = base.uncertainty.transport_delay_s
    if abs(own_delay_s / dt_s - round(own_delay_s / dt_s)) > 1e-6:
        raise ScenarioError(f"{path}: uncertainty.transport_delay_s = {own_delay_s:g} s, the delay the "
                            f"margin adds to, is not a whole number of the bisection's steps of "
                            f"{dt_s:g} s (give --native-dt, or a delay in whole steps of {dt_s:g} s)")
    # the scenario refuses a delay that reaches its end (no command would reach the plant): the
    # bisection tries no longer one (--max-delay-s 1e308 overflowed its count of steps)
    max_delay_s = min(max_delay_s, base.duration_s - own_delay_s - dt_s)
    baseline, _ = load_scenario(path, {**overrides, **variant_overrides("baseline", base),
                                       "dt_s": dt_s})
    linear = linear_prediction(baseline, dt_s, path)
    guess = linear["delay_margin_s"] if linear else None
    results = {}
    for name in variants:
        m = variant_margin(path, name, {**overrides, **variant_overrides(name, base)}, dt_s,
                           guess, max_delay_s, bound_pct, on_trial, own_delay_s)
        results[name] = asdict(m)
    return {"scenario": path.stem, "scenario_file": str(path), "overrides": dict(overrides),
            "own_delay_s": own_delay_s, "duration_s": base.duration_s,
            "variant_laws": {name: variant_law(name, base) for name in variants},
            "scenario_dt_s": base.dt_s, "dt_s": dt_s, "tolerance_s": tolerance_s,
            "resolution_s": dt_s, "tracking_bound_pct": bound_pct, "max_delay_s": max_delay_s,
            "linear": linear, "variants": results}


def override_mapping(path: Path, overrides: Mapping[str, Any] | Sequence[str]) -> dict:
    """``{dotted.key: value}`` from a mapping or from ``KEY=VALUE`` strings (``--set``)."""
    if isinstance(overrides, Mapping):
        return dict(overrides)
    from bench.config.scenario import apply_overrides
    return dict(_flatten(apply_overrides({}, list(overrides), str(path))))


def _flatten(mapping: Mapping, prefix: str = ""):
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            yield from _flatten(value, name + ".")
        else:
            yield name, value


def trial_design_checks(trials: Sequence[Mapping]) -> list[str]:
    """The failing design checks of a variant's trials (as dicts), each once, in order: the
    reason a margin is 0 when the law's design cannot fly at this step."""
    return list(dict.fromkeys(c for t in trials for c in t.get("failing_design_checks", ())))


def describe(m: Mapping) -> str:
    """One variant's margin as text, e.g. ``79.0 ms (flies at 79.0 ms, fails at 80.0 ms)``."""
    if m["status"] == "found":
        return (f"{1e3 * m['margin_s']:.1f} ms (flies at {1e3 * m['margin_s']:.1f} ms, fails at "
                f"{1e3 * m['first_failing_s']:.1f} ms)")
    if m["status"] == "above_max":
        return f"> {1e3 * m['margin_s']:.1f} ms (still flies at the largest delay tried)"
    if m["status"] == NOT_JUDGED:
        return NOT_JUDGED_TEXT
    return "0 ms (fails without any delay)"


def format_report(result: Mapping) -> str:
    """The margins as a few lines of text (ms)."""
    own = result.get("own_delay_s") or 0.0
    beyond = f" beyond the scenario's own {1e3 * own:g} ms" if own else ""
    lines = [f"{result['scenario']}: time-delay margin (largest delay{beyond} that flies without departing "
             f"and with peak |y - y_model| < {result['tracking_bound_pct']:g} % of peak |y_model|)",
             f"  bisection in steps of {1e3 * result['dt_s']:g} ms (scenario dt {1e3 * result['scenario_dt_s']:g} ms)",
             *variant_lines(result)]
    for name, m in result["variants"].items():
        what = describe(m)
        fail = next((t for t in m["trials"] if t["delay_steps"] * result["dt_s"] == m["first_failing_s"]), None)
        how = ""
        if fail is not None:
            how = (f"; at the failing delay: departed at {fail['departure_time_s']:.1f} s" if fail["departed"]
                   else f"; at the failing delay: peak error {fail['peak_tracking_error_pct']:.0f} %")
        lines.append(f"  {name:<10} {what}{how}  [{len(m['trials'])} runs]")
        lines += [f"  {'':<10} design check {c}" for c in trial_design_checks(m["trials"])]
    lin = result["linear"]
    if lin and not lin["linear_closed_loop_stable"]:
        lines.append("  linear (baseline): the linearised loop is unstable without delay (margin 0)")
    elif lin and lin["delay_margin_s"] is not None:
        lines.append(f"  linear (baseline, loop broken at the plant input): {1e3 * lin['delay_margin_s']:.1f} ms "
                     f"= PM {lin['phase_margin_deg']:.1f} deg / {lin['crossover_rad_s']:.2f} rad/s"
                     + (f" - {1e3 * own:g} ms" if own else "")
                     + f"; minus the ZOH's dt/2: {1e3 * lin['delay_margin_minus_zoh_s']:.1f} ms")
    elif lin:
        lines.append("  linear (baseline): no gain crossover")
    else:
        lines.append("  linear (baseline): no linearisation for this plant/controller")
    base = result["variants"].get("baseline")
    beyond_s = base and beyond_linear_s(base["margin_s"], base["status"], lin, result["dt_s"])
    if beyond_s:
        lines.append(f"  note: the baseline flies {1e3 * beyond_s:.1f} ms beyond its linear margin, where its "
                     f"linear loop is unstable but diverges slowly: the {result['duration_s']:g}-s run ends "
                     f"before the error reaches the bound, and a longer duration_s measures it closer")
    return "\n".join(lines)


def beyond_linear_s(margin_s: float, status: str, linear: Mapping | None, dt_s: float) -> float | None:
    """How far (s) a baseline's nonlinear margin (``margin_s``, ``status`` of its bisection)
    lies beyond its ``linear`` prediction less the ZOH's ``dt/2``, when by more than one
    bisection step ``dt_s``; else None.  Past the linear margin a pole pair has crossed into
    the right half-plane with a growth rate that starts at 0, so a finite run can end before
    the error grows to the bound: the measured margin is then the run length's, not the loop's."""
    if status != "found" or not linear or linear.get("delay_margin_minus_zoh_s") is None:
        return None
    beyond = margin_s - linear["delay_margin_minus_zoh_s"]
    return beyond if beyond > dt_s else None
