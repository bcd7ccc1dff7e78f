"""Reuse across a sweep's cases (controllers.design_memo, the parsed base scenarios, the kept
JSBSim models of bench.sim.kept_models) changes nothing: the table with reuse is the table
without it, and each case's per-step log that of a freshly loaded model, to the bit."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bench.flight.build import design_derivatives
from bench.flight.experiment import run_scenario
from bench.sim import kept_models
from bench.studies.sweep import comparable, run_sweep
from controllers import design_memo
from controllers.closed_loop import lyapunov_p
from controllers.linear import zoh_discretize

# Four draws of the Monte Carlo's kind (aero, actuator, delay, sensor and turbulence seeds) on
# the 600-ft/s flying wing, both variants, 2-s flights: one design per variant, new draws.
DRAWS = """\
description: reuse test
base: {baseline: flying_wing_600_baseline, augmented: flying_wing_600_augmented}
set: {duration_s: 2, uncertainty.sensor.noise_std: [0.000873, 0.001745]}
random:
  samples: 4
  seed: 5
  ranges:
    plant.aero_scale.cm_alpha: [0.7, 1.3]
    plant.aero_scale.cm_q: [0.5, 1.5]
    plant.actuator.wn_rad_s: [30.0, 75.0]
    uncertainty.transport_delay_s: [0.0, 0.01]
    uncertainty.sensor.seed: [0, 1000]
    uncertainty.turbulence.severity: [-0.499, 3.499]
    uncertainty.turbulence.seed: [0, 1000]
  integer: [uncertainty.sensor.seed, uncertainty.turbulence.severity, uncertainty.turbulence.seed]
  step: {uncertainty.transport_delay_s: 0.0025}
"""


# Flight conditions of the envelope's kind: a kept model trims where the previous case did not.
GRID = """\
description: reuse test, flight conditions
base: {baseline: flying_wing_300_baseline, augmented: flying_wing_300_augmented}
set: {duration_s: 2}
grid: {plant.speed_fps: [400, 600], plant.altitude_ft: [0, 10000]}
"""


# A mapped stock aircraft (the F-16 and its own FCS), kept across draws the same way.
MAPPED = """\
description: reuse test, mapped aircraft
base: {baseline: f16_600_baseline, mrac: f16_600_mrac}
set: {duration_s: 2}
random:
  samples: 2
  seed: 2
  ranges:
    uncertainty.transport_delay_s: [0.0, 0.02]
    uncertainty.turbulence.severity: [-0.499, 3.499]
    uncertainty.turbulence.seed: [0, 1000]
    uncertainty.input_gain: [0.5, 1.5]
  integer: [uncertainty.turbulence.severity, uncertainty.turbulence.seed]
  step: {uncertainty.transport_delay_s: 0.0025}
"""


@pytest.mark.parametrize("text", [DRAWS, GRID, MAPPED], ids=["draws", "flight conditions", "mapped aircraft"])
def test_the_sweep_table_with_reuse_is_the_table_without_it(tmp_path, text):
    path = tmp_path / "draws.yaml"
    path.write_text(text)
    with design_memo.reuse(False):
        fresh = run_sweep(path, tmp_path / "fresh", workers=1, progress=False)
    # linearise again within the cases: a model that linearised must not be lent to a case
    design_derivatives.cache_clear()
    kept_models.clear()
    hits, models = zoh_discretize.hits, kept_models.stats["reused"]
    reused = run_sweep(path, tmp_path / "reused", workers=1, progress=False)
    assert zoh_discretize.hits > hits              # the designs were reused
    assert kept_models.stats["reused"] > models    # and the loaded models
    assert set(fresh.table["status"]) <= {"ok", "departed"}
    pd.testing.assert_frame_equal(comparable(reused.table), comparable(fresh.table), check_exact=True)


NOISE = {"uncertainty.sensor.noise_std": [0.000873, 0.001745]}
# Cases of the Monte Carlo's kind, 3-s flights: one that departs (slow actuator, aft-heavy
# aero, 20-ms delay, severe turbulence), nominal ones (no uncertainty wrapper: the plant alone
# must undo what the wrapper did), failures (the actuator bypassed, the tanks moved aft).
FLIGHTS = [
    ("depart", "flying_wing_600_augmented",
     {**NOISE, "plant.actuator.wn_rad_s": 30.0, "plant.actuator.zeta": 0.5,
      "plant.aero_scale.cm_alpha": 1.3, "plant.aero_scale.cm_q": 0.5, "plant.aero_scale.cd0": 1.5,
      "uncertainty.transport_delay_s": 0.02, "uncertainty.sensor.seed": 3,
      "uncertainty.turbulence.severity": 3, "uncertainty.turbulence.seed": 7}),
    ("nominal baseline", "flying_wing_600_baseline", {}),
    ("stuck surface, turbulence", "flying_wing_600_augmented",
     {**NOISE, "failures": [{"type": "surface_stuck", "start_s": 1.0}],
      "uncertainty.turbulence.severity": 2, "uncertainty.turbulence.seed": 9,
      "plant.aero_scale.cm_delta": 0.75, "plant.aero_scale.cl_alpha": 1.15}),
    ("cg shift, hardover, gust", "flying_wing_600_baseline",
     {**NOISE, "failures": [{"type": "cg_shift", "aft_in": 2.0, "start_s": 0.5},
                            {"type": "surface_hardover", "direction": "negative", "start_s": 2.0}],
      "uncertainty.gust.magnitude_fps": 10.0, "uncertainty.gust.start_s": 1.0}),
    ("nominal augmented", "flying_wing_600_augmented", {}),
]


def _fly(order: list[int]) -> dict[str, tuple]:
    """Each flight of ``order`` as its (log, departed, summary metrics), kept models on."""
    out = {}
    for i in order:
        label, scenario, overrides = FLIGHTS[i]
        with kept_models.lending():
            outcome = run_scenario(scenario, {"duration_s": 3, **overrides}, plots=False)
        out[label] = (outcome.frame, outcome.result.departed, outcome.summary["metrics"])
    return out


@pytest.mark.parametrize("order", [[0, 1, 2, 3, 4], [4, 3, 2, 1, 0]], ids=["forward", "reversed"])
def test_a_kept_model_flies_the_fresh_models_log_to_the_bit(order):
    with design_memo.reuse(False):
        fresh = _fly(order)                        # every model loaded afresh
    kept_models.clear()
    reused_before = kept_models.stats["reused"]
    kept = _fly(order)
    assert kept_models.stats["reused"] - reused_before == len(order) - 1   # one load, then kept
    assert fresh["depart"][1] and not fresh["nominal baseline"][1]
    for label, (frame, departed, metrics) in fresh.items():
        assert kept[label][1] == departed, label
        np.testing.assert_equal(kept[label][2], metrics, err_msg=label)   # NaN equals NaN
        pd.testing.assert_frame_equal(kept[label][0], frame, check_exact=True, obj=label)


def test_a_reused_result_is_a_copy_the_caller_may_change():
    A, B = np.array([[0.0, 1.0], [-4.0, -0.4]]), np.array([[0.0], [1.0]])
    first, _ = zoh_discretize(A, B, 0.01)
    first[:] = 0.0
    again, _ = zoh_discretize(A, B, 0.01)
    with design_memo.reuse(False):
        computed, _ = zoh_discretize(A, B, 0.01)
    np.testing.assert_array_equal(again, computed)
    assert np.any(again != 0.0)


def test_other_arguments_are_not_answered_from_the_memo():
    A = np.array([[0.0, 1.0], [-4.0, -0.4]])
    P1 = lyapunov_p(A, np.eye(2))
    P2 = lyapunov_p(A, 2.0 * np.eye(2))
    np.testing.assert_allclose(P2, 2.0 * P1)       # Lyapunov P is linear in Q
    assert not np.array_equal(zoh_discretize(A, A[:, :1], 0.01)[0], zoh_discretize(A, A[:, :1], 0.02)[0])


def test_an_argument_that_cannot_be_keyed_is_refused():
    with pytest.raises(TypeError, match="cannot key"):
        zoh_discretize(np.eye(2), np.eye(2), object())


@pytest.mark.parametrize("text, aircraft", [(DRAWS, "flying_wing"), (MAPPED, "jsbsim")],
                         ids=["flying wing", "mapped aircraft"])
def test_two_local_workers_given_the_parents_design_data_give_the_serial_table(tmp_path, text, aircraft):
    from bench.studies.sweep import load_sweep
    from bench.studies.sweep.executors import _design_data
    path = tmp_path / "draws.yaml"
    path.write_text(text)
    design = _design_data(load_sweep(path).cases()[:4])
    # both variants' design point and flight condition: what each worker would linearise
    assert sorted((key[0],) + key[-2:] for key in design) == [(aircraft, 300.0, 5000.0),
                                                             (aircraft, 600.0, 5000.0)]
    # a process given them takes them, and linearises nothing of its own
    from bench.config.scenario import load_scenario
    from bench.flight import build
    plant = load_scenario(load_sweep(path).cases()[0].scenario)[0].plant
    build.design_derivatives.cache_clear()
    build._mapped_derivatives.cache_clear()
    build.preset_derivatives({key: value for key, value in design.items()})
    try:
        for key, value in design.items():
            assert build.aircraft_derivatives(plant, *key[-2:]) is value
    finally:
        build._PRESET.clear()
        build.design_derivatives.cache_clear()
        build._mapped_derivatives.cache_clear()
    serial = run_sweep(path, tmp_path / "serial", workers=1, progress=False)
    parallel = run_sweep(path, tmp_path / "parallel", workers=2, progress=False)
    pd.testing.assert_frame_equal(comparable(parallel.table), comparable(serial.table), check_exact=True)


class _FakeFDM:
    """Enough of an FGFDMExec for kept_models: one read-write property."""

    def __init__(self):
        self.props = {"fcs/x": 0.0}
        self.resets = 0

    def query_property_catalog(self, _):
        return "fcs/x (RW)\nfcs/y (R)"

    def __getitem__(self, name):
        return self.props[name]

    def __setitem__(self, name, value):
        self.props[name] = value

    def reset_to_initial_conditions(self, mode):
        self.resets += 1


def test_a_kept_model_is_restored_and_in_one_threads_hands_at_a_time():
    import threading
    kept_models.clear()
    key = ("fake", 0.01, "/")
    holding, release = threading.Event(), threading.Event()
    got = {}

    def case_a():
        with kept_models.lending():
            got["a"] = kept_models.load(key, _FakeFDM)
            got["a"]["fcs/x"] = 5.0               # its flight changes the model
            holding.set()
            release.wait(10)
    a = threading.Thread(target=case_a)
    a.start()
    holding.wait(10)
    with kept_models.lending():                   # another thread's case meanwhile: its own model
        got["b"] = kept_models.load(key, _FakeFDM)
    assert got["b"] is not got["a"]
    release.set()
    a.join(10)
    with kept_models.lending():
        again = kept_models.load(key, _FakeFDM)
        other = kept_models.load(key, _FakeFDM)
    assert {id(again), id(other)} == {id(got["a"]), id(got["b"])}
    assert got["a"]["fcs/x"] == 0.0 and got["a"].resets == 1   # written back, JSBSim reset
    assert kept_models.load(key, _FakeFDM) not in (got["a"], got["b"])   # outside lending: fresh
    kept_models.clear()
