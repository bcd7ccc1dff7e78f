"""Loop-gain margin of a scenario's nonlinear closed loop: bisection on a gain at the plant
input, upward and downward, and the linear prediction for the baseline beside it.

An adaptive loop has no transfer function, so its gain margin is measured the way its
time-delay margin is (:mod:`bench.studies.delay_margin`; NASA's IRAC evaluations on the GTM and the
L1 flight tests measure both on the nonlinear simulation): a gain ``k`` is inserted at the
plant input (``uncertainty.input_gain``, :mod:`bench.sim.uncertainty`: the plant receives
``k u``), and the margin is the range of ``k`` over which the whole scenario flies **without
departing and within the tracking bound** of the delay margin
(:func:`bench.studies.delay_margin.passes_bound`: peak ``|y - y_model|`` below
:data:`~bench.studies.delay_margin.TRACKING_BOUND_PCT` % of peak ``|y_model|``).

Raising the gain of a loop with rate-limited surfaces rarely makes it diverge: where the linear
loop would go unstable, the rate limit holds the oscillation to a bounded limit cycle (the
600-ft/s wing's elevon rides its 80-deg/s limit from about +13 dB on, and still tracks within
the bound at +40 dB).  A sustained oscillation is not flying as designed, so a gain also fails
when the plant input reverses direction more than :data:`LIMIT_CYCLE_FACTOR` times as often as
in the variant's own unity-gain flight (``chatter_u_per_s``, :func:`bench.analysis.metrics.reversals_per_s`;
relative to the variant's own, so a law that chatters by design is judged against itself).

Resolution: gains on a grid of ``tolerance_db`` dB, ``k_n = 10^(+-n tolerance_db / 20)``; the
bisection of :func:`bench.studies.delay_margin.bisect_steps` runs on ``n`` in each direction and
assumes, as every margin does, that a loop that fails at some gain fails at all gains beyond
it in the same direction.  The result per direction is ``[n_pass, n_pass + 1]`` grid steps:
the largest gain that passed and the smallest that failed, in dB (negative downward).

Linear prediction (baseline only, python-control): the loop broken at the plant input,
``L = -P K`` (:func:`bench.studies.delay_margin.baseline_return_ratio`).  At each phase crossover
``w_i`` the gain ``1 / |L(j w_i)|`` puts the Nyquist curve on the critical point; those
above 1 bound the gain from above, those below 1 from below (a loop that is stable only
within a range: a conditionally stable loop, or an unstable open loop).  The sampled loop's
zero-order hold and the rate and position limits are not in ``L``: the bisection shows what
they cost.

Units: gains in dB (``20 log10 k``) and as ratios; time in s.
"""

from __future__ import annotations

import math
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from bench.studies.delay_margin import (NOT_JUDGED, NOT_JUDGED_TEXT, TRACKING_BOUND_PCT, VARIANTS, bisect_steps,
                                        check_positive, fly_summary, judged, passes_bound,
                                        trial_design_checks, variant_law, variant_lines,
                                        variant_overrides)
from bench.studies.notices import Warn, warn_idle_commands, warn_on_stderr

#: Resolution of the bisection, dB.
TOLERANCE_DB = 0.25
#: The search stops (margin reported as "above") past this gain change, dB (a factor 100).
MAX_GAIN_DB = 40.0
#: Upward (k > 1) and downward (k < 1).
DIRECTIONS = ("up", "down")
#: First gain tried in a direction without a linear prediction, dB.
DEFAULT_GUESS_DB = 6.0
#: A limit cycle: the plant input reverses this many times more often than at unity gain
#: (the wing and the F-16 reverse 0.4-0.5 times a second as designed, 5-11 once the limit
#: cycle has set in; 4x separates the two with room either side).
LIMIT_CYCLE_FACTOR = 4.0
#: Reversal rate below which a unity-gain flight counts as smooth, 1/s (the reference of
#: :data:`LIMIT_CYCLE_FACTOR` is never smaller).
SMOOTH_REVERSALS_PER_S = 0.25


def gain_of_db(db: float) -> float:
    """The gain ratio ``10^(db / 20)``."""
    return 10.0 ** (db / 20.0)


@dataclass
class GainTrial:
    """One run at one plant-input gain."""

    gain_db: float
    gain: float
    passed: bool
    departed: bool
    departure_time_s: float | None
    peak_tracking_error_pct: float
    rms_tracking_error: float
    chatter_u_per_s: float
    limit_cycle: bool = False
    #: the adaptive law's design checks that fail in this run
    failing_design_checks: list[str] = field(default_factory=list)


@dataclass
class GainMargin:
    """The gain margin of one variant in one direction.

    ``status``: ``found`` (``margin_db`` passed, ``first_failing_db`` failed),
    ``fails_at_unity`` (margin 0 dB: the loop as designed already fails),
    ``above_max`` (``margin_db`` is the largest change tried and it still passed), or
    ``cannot_be_judged`` (margin NaN: the unity-gain run cannot be judged,
    :func:`bench.studies.delay_margin.judged`).
    ``margin_db`` is negative for the downward direction.
    """

    variant: str
    direction: str
    status: str
    margin_db: float
    first_failing_db: float | None
    trials: list[GainTrial] = field(default_factory=list)


def fly_gain(scenario: str | Path, overrides: Mapping[str, Any], gain_db: float,
             bound_pct: float = TRACKING_BOUND_PCT,
             unity_chatter_per_s: float | None = None, own_gain: float = 1.0) -> GainTrial:
    """Fly the scenario with the plant-input gain ``10^(gain_db / 20)`` on top of its own
    ``uncertainty.input_gain`` (``own_gain``): the margin is the scenario's, as written.

    ``unity_chatter_per_s``: the variant's reversal rate at unity gain, against which a
    limit cycle is judged (None: this is the unity-gain flight, never a limit cycle).
    """
    from bench.analysis.assumptions import failing_design_checks
    gain = gain_of_db(gain_db)
    s = fly_summary(scenario, {**overrides, "uncertainty.input_gain": own_gain * gain})
    m = s["metrics"]
    chatter = float(m["chatter_u_per_s"])
    limit_cycle = (unity_chatter_per_s is not None and
                   chatter > LIMIT_CYCLE_FACTOR * max(unity_chatter_per_s, SMOOTH_REVERSALS_PER_S))
    return GainTrial(gain_db, gain, passes_bound(s, bound_pct) and not limit_cycle,
                     bool(s["run"]["departed"]), s["run"]["departure_time_s"],
                     float(m["peak_tracking_error_pct"]), float(m["rms_tracking_error"]), chatter,
                     limit_cycle, failing_design_checks(s["design"]))


def variant_gain_margin(scenario: str | Path, variant: str, direction: str,
                        overrides: Mapping[str, Any], tolerance_db: float = TOLERANCE_DB,
                        max_gain_db: float = MAX_GAIN_DB, guess_db: float | None = None,
                        bound_pct: float = TRACKING_BOUND_PCT,
                        on_trial: Callable[[str, GainTrial], None] | None = None) -> GainMargin:
    """Bisect the plant-input gain of one variant in one direction on a ``tolerance_db`` grid."""
    if direction not in DIRECTIONS:
        raise ValueError(f"direction must be one of {DIRECTIONS}, got {direction!r}")
    sign = 1.0 if direction == "up" else -1.0
    from bench.config.scenario import load_scenario
    own_gain = load_scenario(scenario, overrides)[0].uncertainty.input_gain
    trials: dict[int, GainTrial] = {}

    def passes(n: int) -> bool:
        if n not in trials:     # bisect_steps flies n = 0 first: the reference of a limit cycle
            unity = trials[0].chatter_u_per_s if n else None
            trials[n] = fly_gain(scenario, overrides, sign * n * tolerance_db, bound_pct, unity, own_gain)
            if on_trial is not None:
                on_trial(variant, trials[n])
        return trials[n].passed

    guess = abs(guess_db) if guess_db and math.isfinite(guess_db) else DEFAULT_GUESS_DB
    n_max = max(1, int(math.floor(max_gain_db / tolerance_db + 1e-9)))
    n_pass, n_fail = bisect_steps(passes, max(1, int(round(guess / tolerance_db))), n_max)
    ordered = [trials[n] for n in sorted(trials)]
    if n_pass < 0 and not judged(trials[0].departed, trials[0].peak_tracking_error_pct):
        return GainMargin(variant, direction, NOT_JUDGED, float("nan"), None, ordered)
    if n_pass < 0:
        return GainMargin(variant, direction, "fails_at_unity", 0.0, 0.0, ordered)
    margin = sign * n_pass * tolerance_db
    if n_fail is None:
        return GainMargin(variant, direction, "above_max", margin, None, ordered)
    return GainMargin(variant, direction, "found", margin, sign * n_fail * tolerance_db, ordered)


# --------------------------------------------------------------------- linear prediction
def linear_gain_prediction(scenario, source: str | Path = "scenario") -> dict | None:
    """The baseline's linear gain margins with the loop broken at the plant input, the
    scenario's own ``uncertainty.transport_delay_s`` in the loop as it flies; or None."""
    import control
    from bench.analysis.flight_analysis import linear_gain_margins, transport_delay
    from bench.studies.delay_margin import baseline_return_ratio
    L = baseline_return_ratio(scenario, source)
    if L is None:
        return None
    return linear_gain_margins(control.series(transport_delay(scenario.uncertainty.transport_delay_s), L))


# ------------------------------------------------------------------------------ driver
def gain_margins(scenario: str | Path, overrides: Mapping[str, Any] | Sequence[str] = (),
                 tolerance_db: float = TOLERANCE_DB, max_gain_db: float = MAX_GAIN_DB,
                 bound_pct: float = TRACKING_BOUND_PCT, variants: Sequence[str] = VARIANTS,
                 directions: Sequence[str] = DIRECTIONS,
                 on_trial: Callable[[str, GainTrial], None] | None = None,
                 warn: Warn = warn_on_stderr) -> dict:
    """Loop-gain margins of a scenario's variants in each direction, and the linear prediction.

    ``warn`` is told, before anything flies, of each command that never moves in the run
    (:func:`bench.studies.notices.warn_idle_commands`; its margins cannot be judged).

    Returns
    -------
    dict
        Plain data: ``scenario``, ``tolerance_db``, ``max_gain_db``, ``tracking_bound_pct``,
        ``linear`` (the baseline's prediction, or None), ``variants``
        (``{name: {direction: GainMargin as dict}}``).

    Raises
    ------
    bench.errors.ScenarioError
        For a scenario that does not validate or a non-positive tolerance or range.
    """
    from bench.config.scenario import load_scenario, resolve_path
    from bench.errors import ScenarioError
    check_positive("--tolerance-db", tolerance_db, "dB")
    check_positive("--max-gain-db", max_gain_db, "dB")
    check_positive("--bound-pct", bound_pct, "per cent")
    from bench.studies.delay_margin import override_mapping
    path = resolve_path(scenario)
    overrides = override_mapping(path, overrides)
    base, _ = load_scenario(path, overrides)
    own_db = 20.0 * math.log10(base.uncertainty.input_gain)
    largest_db = 20.0 * (math.log10(sys.float_info.max) - 8.0) - abs(own_db)   # 8 decades to spare
    if max_gain_db > largest_db:     # 10^(+-dB / 20) times the own gain: inf, or 0 (refused as no gain)
        raise ScenarioError(f"--max-gain-db {max_gain_db:g}: a loop gain of 10^(+-{max_gain_db:g} / 20) times "
                            f"the scenario's own ({base.uncertainty.input_gain:g}) is beyond double precision; "
                            f"give at most {largest_db:.0f} dB")
    warn_idle_commands(base, warn)
    baseline, _ = load_scenario(path, {**overrides, **variant_overrides("baseline", base)})
    linear = linear_gain_prediction(baseline, path)
    results: dict[str, dict] = {}
    for name in variants:
        results[name] = {}
        for direction in directions:
            guess = None if linear is None else linear["upper_db" if direction == "up" else "lower_db"]
            m = variant_gain_margin(path, name, direction, {**overrides, **variant_overrides(name, base)},
                                    tolerance_db, max_gain_db, guess, bound_pct, on_trial)
            results[name][direction] = asdict(m)
    return {"scenario": path.stem, "scenario_file": str(path), "overrides": dict(overrides),
            "tolerance_db": tolerance_db, "max_gain_db": max_gain_db,
            "tracking_bound_pct": bound_pct, "linear": linear,
            "variant_laws": {name: variant_law(name, base) for name in variants}, "variants": results}


def describe(m: Mapping) -> str:
    """One direction's margin as text, e.g. ``+11.75 dB (fails at +12.00 dB)``."""
    if m["status"] == "found":
        return f"{m['margin_db']:+.2f} dB (fails at {m['first_failing_db']:+.2f} dB)"
    if m["status"] == "above_max":
        return f"beyond {m['margin_db']:+.2f} dB (still flies at the largest change tried)"
    if m["status"] == NOT_JUDGED:
        return NOT_JUDGED_TEXT
    return "0 dB (fails as designed)"


def failing_how(m: Mapping) -> str:
    """How the first failing gain failed: departed, limit cycle, or beyond the tracking bound."""
    fail = next((t for t in m["trials"] if t["gain_db"] == m["first_failing_db"]), None)
    if fail is None:
        return ""
    if fail["departed"]:
        return f"departs at {fail['departure_time_s']:.1f} s"
    if fail["limit_cycle"]:
        return f"limit cycle ({fail['chatter_u_per_s']:.1f} reversals/s)"
    return f"peak error {fail['peak_tracking_error_pct']:.0f} %"


def format_report(result: Mapping) -> str:
    """The margins as a few lines of text (dB)."""
    lines = [f"{result['scenario']}: loop-gain margin (gain at the plant input over which the loop "
             f"flies without departing and with peak |y - y_model| < {result['tracking_bound_pct']:g} % "
             f"of peak |y_model|), grid {result['tolerance_db']:g} dB", *variant_lines(result)]
    for name, dirs in result["variants"].items():
        parts = [f"{d}: {describe(m)}" + (f", {failing_how(m)}" if failing_how(m) else "")
                 + f" [{len(m['trials'])} runs]" for d, m in dirs.items()]
        lines.append(f"  {name:<10} " + "; ".join(parts))
        lines += [f"  {'':<10} design check {c}"
                  for c in trial_design_checks([t for m in dirs.values() for t in m["trials"]])]
    lin = result["linear"]
    if lin is None:
        lines.append("  linear (baseline): no linearisation for this plant/controller")
    elif not lin["linear_closed_loop_stable"]:
        lines.append("  linear (baseline): the linearised loop is unstable at unit gain")
    else:
        up = "infinite" if lin["upper_db"] is None else f"{lin['upper_db']:+.2f} dB"
        down = "infinite" if lin["lower_db"] is None else f"{lin['lower_db']:+.2f} dB"
        lines.append(f"  linear (baseline, loop broken at the plant input): up {up}, down {down}")
    return "\n".join(lines)
