"""Monte Carlo statistics of a sweep table, and the shipped Monte Carlo sweep (one property per test)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from bench.studies.sweep.monte_carlo import analyse, clopper_pearson, paired, summarise
from bench.studies.sweep import load_sweep, parameter_points
from bench.config.uncertainty import UncertaintyConfig


def _table(errors, departed, variant="augmented", status=None):
    n = len(errors)
    return pd.DataFrame({"case": range(n), "variant": variant, "draw": range(n),
                         "status": status or ["departed" if d else "ok" for d in departed],
                         "departed": departed, "rms_tracking_error": errors,
                         "peak_tracking_error": [3 * e for e in errors]})


@pytest.mark.parametrize("n", [5, 50, 300])
def test_clopper_pearson_upper_bound_with_no_departure_is_the_closed_form(n):
    # k = 0: P(0 of n | p) = (1 - p)^n = alpha/2  ->  p = 1 - (alpha/2)^(1/n)
    assert clopper_pearson(0, n, 0.95) == pytest.approx((0.0, 1 - 0.025 ** (1 / n)), rel=1e-9)


@pytest.mark.parametrize("n", [5, 300])
def test_clopper_pearson_lower_bound_with_all_departed_is_the_closed_form(n):
    assert clopper_pearson(n, n, 0.95) == pytest.approx((0.025 ** (1 / n), 1.0), rel=1e-9)


def test_clopper_pearson_brackets_the_observed_share():
    lo, hi = clopper_pearson(7, 40)
    assert lo < 7 / 40 < hi


def test_a_departed_draw_counts_as_an_infinite_error():
    t = _table([1.0, 2, 3, 4, 5, 6, 7, 8, 9, 10], [False] * 8 + [True] * 2)
    row = summarise(t).iloc[0]
    assert row["p_departure"] == pytest.approx(0.2)
    assert math.isinf(row["rms_tracking_error_p95"])              # beyond the 80 % that flew
    assert row["rms_tracking_error_p50"] == 5.0                   # an actual draw
    assert row["rms_tracking_error_p95_flown"] <= 8.0             # the flown draws alone


def test_cases_that_could_not_be_flown_are_left_out_of_the_statistics():
    t = _table([1.0, 2.0, float("nan")], [False, True, False], status=["ok", "departed", "error"])
    row = summarise(t).iloc[0]
    assert (row["draws"], row["departed"], row["not_flown"]) == (2, 1, 1)


def test_paired_comparison_matches_draws_by_their_parameters():
    a = _table([1.0, 1.0, 5.0], [False, True, False], "augmented")
    b = _table([2.0, 2.0, 4.0], [False, False, False], "baseline")
    p = paired(pd.concat([a, b], ignore_index=True))
    assert (p["only_augmented_departs"], p["both_fly"]) == (1, 2)
    assert p["augmented_smaller_rms_tracking_error_share"] == 0.5


def test_analysis_writes_table_summary_and_figure(tmp_path):
    t = pd.concat([_table([1.0, 2.0, 3.0], [False, False, True], "baseline"),
                   _table([0.5, 1.0, 1.5], [False, False, False], "augmented")], ignore_index=True)
    t.to_parquet(tmp_path / "results.parquet", index=False)
    analyse(tmp_path)
    assert all((tmp_path / f"monte_carlo.{ext}").stat().st_size > 0 for ext in ("csv", "json", "png"))


# ------------------------------------------------------------------ the shipped sweep
@pytest.fixture(scope="module")
def mc600():
    return load_sweep("monte_carlo_600")


def test_the_monte_carlo_sweep_flies_a_few_hundred_draws_of_both_variants(mc600):
    assert mc600.sweep.random.samples >= 200
    assert set(mc600.sweep.variants) == {"baseline", "augmented"}


def test_every_drawn_delay_is_a_whole_number_of_steps(mc600):
    delays = [p["uncertainty.transport_delay_s"] for p in parameter_points(mc600.sweep)]
    for d in delays:
        UncertaintyConfig(transport_delay_s=d).delay_steps(0.0025)     # raises if not
    assert len(set(delays)) == 9                                      # 0 .. 8 steps all drawn


def test_turbulence_severities_are_drawn_about_equally(mc600):
    sev = np.array([p["uncertainty.turbulence.severity"] for p in parameter_points(mc600.sweep)])
    counts = np.bincount(sev, minlength=4)
    n = sev.size
    # binomial standard deviation of each count: sqrt(n p (1 - p)), p = 1/4; allow 4 of them
    assert set(np.unique(sev)) == {0, 1, 2, 3}
    assert np.all(np.abs(counts - n / 4) < 4 * math.sqrt(n * 0.25 * 0.75))


def test_paired_comparison_counts_a_point_drawn_twice_as_two_draws():
    a = _table([1.0, 1.0, 5.0], [False, False, False], "augmented").assign(draw=[0, 0, 1])
    b = _table([2.0, 2.0, 4.0], [False, False, True], "baseline").assign(draw=[0, 0, 1])
    p = paired(pd.concat([a, b], ignore_index=True))
    assert (p["draws"], p["both_fly"], p["only_baseline_departs"]) == (3, 2, 1)
    assert p["augmented_smaller_rms_tracking_error_share"] == 1.0
