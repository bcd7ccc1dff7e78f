"""Scenario files: schema, loading, ``extends``, overrides and validation.

A scenario is a YAML mapping validated against :class:`Scenario`.  Unknown
keys, wrong types, missing required keys and non-physical values are refused
with one :class:`ScenarioError` naming the file and the dotted key.

``extends: other.yaml`` (a path relative to the file, or a shipped scenario's
name such as ``simple_augmented``; or a list of them, merged in order) starts
from another scenario and deep-merges this file's keys over it; a section whose
``type`` changes is replaced whole.  A relative file path in a parent
(``plant.model``, ``controller.matrices``) stays relative to the parent.  Overrides
(``--set nn.gamma1=50``) are applied to the merged mapping before validation,
so they obey the same rules; values are parsed as YAML (``50``, ``true``,
``[1, 2]``), and a mapping (``nn={gamma1: 50}``) merges into its section as a file's would.
"""

from __future__ import annotations

import copy
import functools
import math
import re
import sys
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Mapping, Sequence, Union

from pydantic import Discriminator, Field, Tag, ValidationError, field_validator, model_validator

from bench.config.command_signals import (CommandVector, Sinusoid, SmoothedSteps, doublet_train,
                                   square_wave)
from bench.config.base import StrictModel
from bench.config.controller_matrices import StateSpaceControllerConfig, matrix_file_beside
from bench.errors import ScenarioError
from bench.resources import SCENARIO_DIR
from bench.config.yaml_text import YAMLError, describe_error, parse_yaml
from bench.config.failures import FailuresSection
from bench.config.file_kinds import wrong_kind
from controllers.design_memo import enabled as reuse_enabled
from bench.config.uncertainty import UncertaintyConfig, UncertaintySection

#: Most steps one run may take.  The runner holds the whole log in memory (one float64
#: per column and step, about 50 columns for the flying wing) and the DataFrame and the
#: Parquet writer each hold another copy: 1e6 steps is ~0.4 GB per copy, and 10x the
#: longest shipped scenario (100 s at 1 ms).
MAX_STEPS = 1_000_000
#: Most hidden neurons.  V (inputs x N) and W (N+1 x outputs) are updated every step
#: (O(N x inputs) work per step); 1000 is 100x the paper's 10 and keeps a run at
#: MAX_STEPS within minutes, where 1e8 would allocate gigabytes before the first step.
MAX_HIDDEN_NEURONS = 1000
#: Most command transitions.  Sampling the command costs one pass over the time grid per
#: transition, so this bounds the command's cost at MAX_STEPS steps to ~1e9 operations.
MAX_COMMAND_TRANSITIONS = 1000


#: The plants each controller type can fly (a state_space controller flies any plant
#: whose sizes fit its matrices; that is checked when the run is built).
CONTROLLER_PLANTS = {"simple_pi_state_feedback": ("simple_nominal", "simple_true"),
                     "alpha_autopilot": ("flying_wing", "jsbsim")}


# --------------------------------------------------------------------------- plants
class SimplePlantConfig(StrictModel):
    """The simple example's plants: ``simple_nominal`` (Eq. 35) or ``simple_true`` (Eq. 38)."""

    type: Literal["simple_nominal", "simple_true"]
    x0: tuple[float, float] = (0.0, 0.0)
    state_bound: float = Field(100.0, gt=0, description="departure when |x| exceeds this")


#: Log columns every run has (bench/sim/runner.py): a plant's own names may not take them.
LOG_COLUMN_STEMS = ("time_s", "y_cmd", "y", "y_model", "u_nominal", "u_adaptive", "u_robust", "u",
                    "e", "z_model")


def _is_log_column(name: str) -> bool:
    stem, _, index = name.rpartition("_")
    return name in LOG_COLUMN_STEMS or (stem in LOG_COLUMN_STEMS and index.isdigit())


class PolynomialPlantConfig(StrictModel):
    """Your own ODE plant, polynomial in the state and the input (``plant.type: polynomial``)::

        x_dot = F phi(x, u),   phi_t = prod_i x_i^E[t, i] prod_j u_j^E[t, n + j],   y = C x

    flown by RK4 with ``u`` held over each step (:mod:`bench.sim.plants.polynomial`); a linear
    plant is the case of degree-one terms.  ``channels`` adds logged combinations of the
    same monomials (e.g. a known model error), one coefficient per term.
    """

    type: Literal["polynomial"]
    states: tuple[str, ...] = Field(min_length=1, description="state names, with units (log columns)")
    inputs: int = Field(ge=1, description="number of inputs u")
    exponents: tuple[tuple[int, ...], ...] = Field(
        min_length=1, description="one row per monomial: exponents of each state, then each input")
    absolute: tuple[tuple[int, ...], ...] | None = Field(
        None, description="the shape of exponents: exponents of |x_i| factors, a term being "
        "prod x_i^E |x_i|^A (|phi| p: E [0, 1], A [1, 0])")
    F: tuple[tuple[float, ...], ...] = Field(description="(n states x n terms) coefficients of x_dot")
    C: tuple[tuple[float, ...], ...] = Field(description="(k outputs x n states): y = C x")
    channels: dict[str, tuple[float, ...]] = Field(
        default_factory=dict, description="extra logged channel name -> one coefficient per term")
    output_labels: tuple[str, ...] | None = None
    x0: tuple[float, ...] | None = Field(None, description="initial state (default zeros)")
    state_bound: float = Field(100.0, gt=0, description="departure when some |x_i| exceeds this")
    measured: tuple[str, ...] | None = Field(None, min_length=1, description="the states the "
                                             "controller measures, by name (default: all); the "
                                             "others are unmodelled dynamics")

    @model_validator(mode="after")
    def _shapes(self):
        n, m, n_t = len(self.states), self.inputs, len(self.exponents)
        clash = [name for name in (*self.states, *self.channels) if _is_log_column(name)]
        if clash:
            raise ValueError(f"states/channels {clash}: the log already has columns of that name "
                             f"({', '.join(LOG_COLUMN_STEMS)}, with _0, _1 ... for vectors); "
                             "rename them")
        if self.measured is not None:
            unknown = [s for s in self.measured if s not in self.states]
            if unknown or len(set(self.measured)) != len(self.measured):
                raise ValueError(f"measured: {unknown or list(self.measured)} must be distinct "
                                 f"names among states {list(self.states)}")
        for key, rows, shape in (("exponents", self.exponents, (n_t, n + m)), ("F", self.F, (n, n_t)),
                                 ("C", self.C, (len(self.C), n))):
            if len(rows) != shape[0] or any(len(r) != shape[1] for r in rows):
                raise ValueError(f"{key}: expected {shape[0]} rows of {shape[1]} entries "
                                 f"({'terms x (states + inputs)' if key == 'exponents' else 'rows x columns'})")
        if not self.C:
            raise ValueError("C: at least one controlled output row is needed")
        if any(e < 0 for r in self.exponents for e in r):
            raise ValueError("exponents: must be >= 0")
        if self.absolute is not None and (len(self.absolute) != n_t
                                          or any(len(r) != n + m for r in self.absolute)
                                          or any(e < 0 for r in self.absolute for e in r)):
            raise ValueError(f"absolute: expected {n_t} rows of {n + m} entries >= 0 (the shape "
                             "of exponents)")
        bad = [name for name, row in self.channels.items() if len(row) != n_t]
        if bad:
            raise ValueError(f"channels {bad}: need one coefficient per term ({n_t})")
        if self.x0 is not None and len(self.x0) != n:
            raise ValueError(f"x0: expected {n} entries (one per state), got {len(self.x0)}")
        if self.output_labels is not None and len(self.output_labels) != len(self.C):
            raise ValueError(f"output_labels: expected {len(self.C)} (one per row of C)")
        return self


def _plant_configs() -> tuple:
    # the config modules, not the plants: importing the schema must not import JSBSim
    from bench.config.flying_wing import FlyingWingPlantConfig
    from bench.config.jsbsim import JSBSimPlantConfig
    return (SimplePlantConfig, PolynomialPlantConfig, FlyingWingPlantConfig, JSBSimPlantConfig)


PlantConfig = Annotated[Union[_plant_configs()], Field(discriminator="type")]


# ----------------------------------------------------------------------- controllers
class SimpleControllerConfig(StrictModel):
    """PI outer loop + state feedback of the simple example (Eqs. 36-37, READING.md)."""

    type: Literal["simple_pi_state_feedback"]
    k_p: float = 7.3
    k_i: float = Field(2.2, description="integral gain, 1/s; the PI's integrator is realised with "
                       "gain K_i (READING.md), so it must not be 0")
    k_state: tuple[float, float] = Field((8.0, 4.0), description="u_xi = -(k0 x1 + k1 x2)")

    @field_validator("k_i")
    @classmethod
    def _an_integrator(cls, k_i: float) -> float:
        if k_i == 0.0:
            raise ValueError("must not be 0: the PI outer loop (Eqs. 36-37) realises its integrator "
                             "with gain K_i (READING.md)")
        return k_i


class AlphaAutopilotConfig(StrictModel):
    """The flight example's alpha autopilot (Fig. 13): inverting q loop + PI of Eq. (48),
    designed from the aircraft's linearisation at one design point, never rescheduled."""

    type: Literal["alpha_autopilot"]
    design_speed_fps: float = Field(300.0, gt=0, description="design-point airspeed, ft/s")
    design_altitude_ft: float = Field(5000.0, description="design-point altitude, ft")
    omega_n_rad_s: float = Field(3.0, gt=0, description="desired alpha-loop natural frequency")
    zeta: float = Field(0.7, gt=0, description="desired alpha-loop damping ratio")

    @property
    def q_loop_rad_s(self) -> float:
        """``1 / tau_q = 2 zeta omega_n`` (Eq. 48, as ``controllers.alpha_autopilot`` designs it),
        rad/s: how fast the inverting inner loop makes q follow q_c."""
        return 2.0 * self.zeta * self.omega_n_rad_s

    @model_validator(mode="after")
    def _a_q_loop(self):
        """The q loop's time constant ``tau_q = 1 / (2 zeta omega_n)`` (Eq. 48) is a finite time
        (zeta 1e308 made it 0, a ZeroDivisionError in the design; omega_n 1e-320 infinite), and
        ``1/tau_q`` can be squared (omega_n 1e-200 cannot)."""
        rate = self.q_loop_rad_s
        tau_q_s = 1.0 / rate if rate > 0 else math.inf
        if not (math.isfinite(rate) and math.isfinite(tau_q_s)):
            raise ValueError(f"omega_n_rad_s = {self.omega_n_rad_s:g} rad/s and zeta = {self.zeta:g} make "
                             f"the q loop's time constant tau_q = 1/(2 zeta omega_n) = {tau_q_s:g} s, no "
                             f"finite time; give a loop that can be designed (the paper's: 3 rad/s, 0.7)")
        if rate * rate == 0.0:
            # omega_n 1e-200: "LinAlgError: Singular matrix" where Eq. (25) solves B'B = (1/tau_q)^2
            raise ValueError(f"omega_n_rad_s = {self.omega_n_rad_s:g} rad/s and zeta = {self.zeta:g} make "
                             f"the q loop's bandwidth 1/tau_q = 2 zeta omega_n = {rate:g} rad/s, whose square "
                             f"(B'B of the outer-loop plant in Eq. 25) is 0 in double precision; give a loop "
                             f"that can be designed (the paper's: 3 rad/s, 0.7)")
        return self


ControllerConfig = Annotated[Union[SimpleControllerConfig, AlphaAutopilotConfig,
                                   StateSpaceControllerConfig], Field(discriminator="type")]


# ------------------------------------------------------------------------------- NN
def check_uniform_scale(scale: float) -> float:
    """A scale ``s`` of initial weights drawn from ``U(-s, s)`` whose range ``2 s`` is a float
    (numpy raised "high - low range exceeds valid bounds" above 8.99e307)."""
    if not math.isfinite(2.0 * scale):
        raise ValueError("the weights are drawn from U(-scale, scale), whose width 2 x scale "
                         "overflows a float; give a scale below 8.9e307")
    return scale


class NNInputScaleConfig(StrictModel):
    """Multipliers on each NN input group (Assumption 4); 1 keeps the controller's units."""

    bias: float = 1.0
    z: float | tuple[float, ...] = 1.0
    y_c: float = 1.0
    y_c_dot: float = 1.0
    u_ad: float = 1.0
    z_norm: float = 1.0


class AdaptiveLawConfig(StrictModel):
    """What every adaptive law's section has: ``enabled`` (at most one law per scenario;
    none flies the baseline), the Lyapunov ``Q`` behind the ``P`` of every law, and
    ``build_law(design)``.  A law's section is a subclass, and a field of :class:`Scenario`
    named by ``section``."""

    section: ClassVar[str]
    enabled: bool = False
    q_diag: tuple[float, ...] | None = Field(None, description="Lyapunov Q diagonal; default identity")

    @field_validator("q_diag")
    @classmethod
    def _positive_q(cls, q_diag):
        if q_diag is not None and not all(q > 0 for q in q_diag):
            raise ValueError(f"every entry must be > 0 (Q positive definite), got {list(q_diag)}")
        return q_diag

    def build_law(self, design):
        """The law of this section for an :class:`~controllers.adaptive.interface.AdaptiveDesign`."""
        raise NotImplementedError


class NNConfig(AdaptiveLawConfig):
    """The paper's adaptive law (Eqs. 29-34).  ``enabled: false`` flies the baseline."""

    section: ClassVar[str] = "nn"
    hidden_neurons: int = Field(10, ge=1, le=MAX_HIDDEN_NEURONS)
    gamma1: float = Field(100.0, gt=0)
    gamma2: float = Field(1000.0, gt=0)
    lambda1: float = Field(0.01, ge=0)
    lambda2: float = Field(0.01, ge=0)
    k_z: float = Field(10.0, ge=0)
    k_v: float = Field(1.0, ge=0)
    z_bar: float = Field(100.0, ge=0)
    activation_potential: float = Field(1.0, gt=0)
    zeta_epsilon: float = Field(0.0, ge=0, description="smoothing of zeta/||zeta|| in Eq. 31")
    learning: bool = True
    robust: bool = True
    seed: int = Field(0, ge=0, description="seed of the initial weights (numpy refuses negative seeds)")
    w1_init_scale: float = Field(0.1, ge=0)
    _w1_scale = field_validator("w1_init_scale")(lambda cls, v: check_uniform_scale(v))
    input_scale: NNInputScaleConfig = NNInputScaleConfig()

    def build_law(self, design):
        """The NN of this section for an :class:`~controllers.adaptive.interface.AdaptiveDesign`."""
        from controllers.adaptive import sharma_calise
        # this section is the law's gains and input_scale its multipliers (the law reads
        # their attributes): one form of each gain from YAML to the compiled step
        return sharma_calise.build(design, self, self.hidden_neurons, self.seed,
                                   self.w1_init_scale, self.input_scale)


# ----------------------------------------------------------------------------- MRAC
class StatesRegressorConfig(StrictModel):
    """``Phi = [z; 1]``: the closed-loop states and a bias."""

    type: Literal["states"]


class StatesAndCommandRegressorConfig(StrictModel):
    """``Phi = [z; y_c; 1]``: direct MRAC's feedback and feedforward gains, and a bias."""

    type: Literal["states_and_command"]


class MonomialsRegressorConfig(StrictModel):
    """``Phi = [prod_j z_j^E[t, j] ...; 1]``: a known uncertainty structure's own terms."""

    type: Literal["monomials"]
    exponents: tuple[tuple[int, ...], ...] = Field(min_length=1, description="one row per "
                                                   "term: the exponent of each state of z")
    absolute: tuple[tuple[int, ...], ...] | None = Field(
        None, description="the shape of exponents: exponents of |z_j| factors")

    @model_validator(mode="after")
    def _shapes(self):
        if any(e < 0 for r in (*self.exponents, *(self.absolute or ())) for e in r):
            raise ValueError("exponents and absolute: must be >= 0")
        if self.absolute is not None and [len(r) for r in self.absolute] != [len(r) for r in self.exponents]:
            raise ValueError("absolute: must have the shape of exponents")
        return self


class RBFRegressorConfig(StrictModel):
    """Gaussian radial basis functions of z, and a bias."""

    type: Literal["rbf"]
    centres: list[tuple[float, ...]] = Field(min_length=1, description="one centre per RBF, "
                                             "n_z coordinates each, in the units of z")
    width: float = Field(gt=0, description="w of exp(-||z - c||^2 / (2 w^2)), units of z")

    @field_validator("width")
    @classmethod
    def _a_width_squared(cls, width: float) -> float:
        """``2 w^2``, the denominator of every basis function, is a positive number (a width
        of 1e-320 squared to 0: a ZeroDivisionError in the compiled step)."""
        if not 2.0 * width * width > 0.0:
            raise ValueError("too small to compute with: 2 w^2, the denominator of each basis "
                             "function, is 0 in double precision (below w = 1.1e-154)")
        return width


class NNFeaturesRegressorConfig(StrictModel):
    """The paper's hidden layer (Eq. 30) with fixed, seeded input weights on ``[1; z]``."""

    type: Literal["nn_features"]
    hidden_neurons: int = Field(10, ge=1, le=MAX_HIDDEN_NEURONS)
    activation_potential: float = Field(1.0, gt=0)
    w1_init_scale: float = Field(1.0, gt=0, description="W1 ~ U(-scale, scale)")
    seed: int = Field(0, ge=0)

    _w1_scale = field_validator("w1_init_scale")(lambda cls, v: check_uniform_scale(v))


RegressorConfig = Annotated[Union[StatesRegressorConfig, StatesAndCommandRegressorConfig,
                                  RBFRegressorConfig, NNFeaturesRegressorConfig,
                                  MonomialsRegressorConfig],
                            Field(discriminator="type")]


def check_projection_bound(bound: float | None, tolerance: float) -> None:
    """A projection bound the operator can compute with: (M6) divides by ``eps bound^2``,
    which is 0 in double precision for bounds below about 1e-154 (a ZeroDivisionError
    mid-flight)."""
    if bound is not None and not tolerance * bound * bound >= sys.float_info.min:
        smallest = math.sqrt(sys.float_info.min / tolerance)
        raise ValueError(f"bound = {bound:g} is too small to compute with: the projection divides by "
                         f"tolerance x bound^2, which is 0 in double precision below bound = {smallest:.3g}")


class ProjectionConfig(StrictModel):
    """The projection operator's convex set: ``||Theta[:, j]|| <= bound``."""

    bound: float = Field(gt=0, description="theta_max, in the units of Theta")
    tolerance: float = Field(0.1, gt=0, le=1, description="eps: width of the boundary layer "
                             "(the operator acts once ||theta|| > bound / sqrt(1 + eps))")

    @model_validator(mode="after")
    def _computable(self):
        check_projection_bound(self.bound, self.tolerance)
        return self


class MRACConfig(AdaptiveLawConfig):
    """MRAC augmentation with projection (controllers/adaptive/mrac.py).
    ``enabled: false`` flies the baseline."""

    section: ClassVar[str] = "mrac"
    gamma: float = Field(1.0, gt=0, description="adaptation rate Gamma = gamma I")
    regressor: RegressorConfig = StatesRegressorConfig(type="states")
    projection: ProjectionConfig | None = Field(None, description="null: no projection")
    sigma: float = Field(0.0, ge=0, description="sigma-modification gain")
    e_modification: float = Field(0.0, ge=0, description="e-modification gain mu (on ||zeta||)")
    dead_zone: float = Field(0.0, ge=0, description="e_0: no adaptation while ||e|| <= e_0")

    def build_law(self, design):
        """The MRAC of this section for an :class:`~controllers.adaptive.interface.AdaptiveDesign`."""
        from controllers.adaptive import mrac
        r = self.regressor
        if r.type == "rbf":
            regressor = mrac.Regressor("rbf", centres=r.centres, width=r.width)
        elif r.type == "nn_features":
            regressor = mrac.Regressor("nn_features", activation_potential=r.activation_potential,
                                       W1=mrac.nn_feature_weights(design.n_z, r.hidden_neurons,
                                                                  r.seed, r.w1_init_scale))
        elif r.type == "monomials":
            from controllers.kernels import packed_exponents
            regressor = mrac.Regressor("monomials",
                                       exponents=packed_exponents(r.exponents, r.absolute))
        else:
            regressor = mrac.Regressor(r.type)
        try:
            return mrac.MRAC(design, self, regressor)    # this section is the law's gains
        except ValueError as exc:                 # the sizes only the design knows
            raise ValueError(f"mrac.regressor: {exc}") from None


# ------------------------------------------------------------------------------- L1
class L1FilterConfig(StrictModel):
    """The low-pass filter ``C(s) = (w_c / (s + w_c))^N`` on the adaptive signal."""

    order: int = Field(1, ge=1, le=4, description="N, lags in series (DC gain 1)")
    bandwidth_rad_s: float = Field(gt=0, description="w_c, rad/s; at most 0.2 x the Nyquist "
                                   "rate pi / dt_s")

    @field_validator("bandwidth_rad_s")
    @classmethod
    def _a_finite_time_constant(cls, w_c: float) -> float:
        """``1 / w_c``, the filter's time constant, is a finite time (1e-320 rad/s reached the
        filter's discretisation as SciPy's "Initial time must be nonnegative")."""
        if not math.isfinite(1.0 / w_c):
            raise ValueError(f"{w_c:g} rad/s makes the filter's time constant 1/w_c no finite time; "
                             f"give a bandwidth a filter can have (the shipped: 20 rad/s)")
        return w_c


class L1AdaptationConfig(StrictModel):
    """How the estimate sigma_hat adapts (controllers/adaptive/l1.py, (L3) and (L3'))."""

    type: Literal["piecewise_constant", "gradient"] = "piecewise_constant"
    gamma: float | None = Field(None, gt=0, description="gradient form only: Gamma = gamma I")
    bound: float | None = Field(None, gt=0, description="gradient form only: projection bound "
                                "on ||sigma_hat||")
    tolerance: float = Field(0.1, gt=0, le=1)

    @model_validator(mode="after")
    def _gain_for_gradient(self):
        check_projection_bound(self.bound, self.tolerance)
        if self.type == "gradient" and self.gamma is None:
            raise ValueError("gamma: the gradient adaptation needs a rate (> 0)")
        if self.type == "piecewise_constant" and (self.gamma is not None or self.bound is not None):
            raise ValueError("gamma and bound belong to the gradient adaptation; the piecewise-"
                             "constant one adapts at the sample rate, with no gain")
        return self


class L1Config(AdaptiveLawConfig):
    """L1 adaptive augmentation (controllers/adaptive/l1.py).  ``enabled: false`` flies the
    baseline."""

    section: ClassVar[str] = "l1"
    filter: L1FilterConfig = L1FilterConfig(bandwidth_rad_s=20.0)
    adaptation: L1AdaptationConfig = L1AdaptationConfig()
    lipschitz_bound: float | None = Field(None, gt=0, description="L of the uncertainty, if "
                                          "known: the design condition ||G||_L1 L < 1 is checked")

    def build_law(self, design):
        """The L1 law of this section for an :class:`~controllers.adaptive.interface.AdaptiveDesign`."""
        from controllers.adaptive import l1
        try:
            return l1.L1(design, self)                  # this section is the law's gains
        except ValueError as exc:                 # the limits only the design knows
            key = "l1.lipschitz_bound" if "design condition" in str(exc) else "l1.filter"
            raise ValueError(f"{key}: {exc}") from None


# -------------------------------------------------------------------- integral bias
class IntegralBiasConfig(AdaptiveLawConfig):
    """The smallest law, a bias learned by integrating zeta (controllers/adaptive/integral_bias.py)."""

    section: ClassVar[str] = "integral_bias"
    gamma: float = Field(1.0, gt=0, description="theta_dot = -gamma zeta")

    def build_law(self, design):
        from controllers.adaptive.integral_bias import IntegralBias
        return IntegralBias(design, self.gamma)


# -------------------------------------------------------------------------- command
class _SmoothedCommandConfig(StrictModel):
    """Fields every smoothed-step command has (units of the controlled output, s)."""

    amplitude: float
    start_s: float = Field(1.0, ge=0, description="first transition starts, s")
    rise_time_s: float = Field(1.0, gt=0, description="cosine ramp of each transition, s")


def _ramps_end_before_the_next(rise_time_s: float, between_s: float, name: str) -> None:
    """Each transition's ramp ends before the next transition starts: a longer ramp never
    reaches its level (rise_time_s 30 s on a 20-s square wave peaked at 0.37 of its amplitude)."""
    if rise_time_s > between_s:
        raise ValueError(f"rise_time_s = {rise_time_s:g} s is longer than the {between_s:g} s between "
                         f"transitions ({name}): each ramp would be cut short of its level; make "
                         f"rise_time_s at most {between_s:g} s")


class DoubletTrainConfig(_SmoothedCommandConfig):
    type: Literal["doublet_train"]
    hold_s: float = Field(5.0, gt=0)
    period_s: float = Field(25.0, gt=0)
    count: int = Field(4, ge=1, le=MAX_COMMAND_TRANSITIONS // 3)

    @model_validator(mode="after")
    def _doublets_do_not_overlap(self):
        if 2.0 * self.hold_s > self.period_s:
            raise ValueError(f"the doublets overlap: each lasts 2 hold_s = {2.0 * self.hold_s:g} s, "
                             f"longer than period_s = {self.period_s:g} s between their starts")
        _ramps_end_before_the_next(self.rise_time_s, self.hold_s, "hold_s")
        return self

    def build(self, duration_s: float) -> SmoothedSteps:
        return doublet_train(self.amplitude, self.start_s, self.hold_s, self.period_s,
                             self.count, self.rise_time_s)


class SquareWaveConfig(_SmoothedCommandConfig):
    type: Literal["square_wave"]
    period_s: float = Field(20.0, gt=0)

    @model_validator(mode="after")
    def _ramps_fit(self):
        _ramps_end_before_the_next(self.rise_time_s, 0.5 * self.period_s, "period_s / 2")
        return self

    def build(self, duration_s: float) -> SmoothedSteps:
        return square_wave(self.amplitude, self.start_s, self.period_s, duration_s, self.rise_time_s)


class SineConfig(StrictModel):
    """``y_c = offset + amplitude sin(frequency_rad_s t)`` (units of the controlled output)."""

    type: Literal["sine"]
    offset: float = 0.0
    amplitude: float
    frequency_rad_s: float = Field(gt=0)

    def build(self, duration_s: float) -> Sinusoid:
        return Sinusoid(self.offset, self.amplitude, self.frequency_rad_s)


CommandConfig = Annotated[Union[DoubletTrainConfig, SquareWaveConfig, SineConfig],
                          Field(discriminator="type")]


#: One command, or a list of them (one per controlled output).  The branch is chosen by
#: the input's shape, so an error in a single command is reported at ``command.<key>``.
CommandSection = Annotated[
    Union[Annotated[CommandConfig, Tag("one command")],
          Annotated[list[CommandConfig], Tag("list of commands")]],
    Discriminator(lambda v: "list of commands" if isinstance(v, list) else "one command")]

# ------------------------------------------------------------------------- scenario
FigureName = Literal["response", "phase", "errors", "uncertainty", "controls", "weights", "elevon"]

class Scenario(StrictModel):
    """One closed-loop run: plant + controller (+ one adaptive law) flying a command."""

    description: str = ""
    plant: PlantConfig
    controller: ControllerConfig
    nn: NNConfig = NNConfig()
    mrac: MRACConfig = MRACConfig()
    l1: L1Config = L1Config()
    integral_bias: IntegralBiasConfig = IntegralBiasConfig()
    command: CommandSection = Field(
        description="the command, or a list of commands (one per controlled output)")
    duration_s: float = Field(gt=0)
    dt_s: float = Field(gt=0)
    paper_figures: dict[FigureName, int] = Field(
        default_factory=dict, description="figure name -> the paper's figure number, for titles")
    uncertainty: UncertaintySection = Field(
        UncertaintyConfig(), description="delay, sensor noise, turbulence (bench/sim/uncertainty.py)")
    failures: FailuresSection = Field(
        (), description="failures with a start time (bench/config/failures.py)")
    requirements: str | None = Field(
        None, description="STL requirements file (beside the scenario, or a shipped name such as "
        "'flight'): loaded and checked by bench.flight.experiment before the run is built; each one's "
        "robustness goes into summary.json (bench/analysis/requirements.py)")

    @field_validator("dt_s")
    @classmethod
    def _wing_actuator_steps(cls, dt_s: float, info):
        """The wing's elevon actuator is stable as the aircraft steps it (explicit Heun, one step
        of ``dt_s``): above its largest step it limit-cycles on its rate limit in level flight."""
        plant = info.data.get("plant")
        if getattr(plant, "type", None) != "flying_wing":
            return dt_s
        from bench.config.flying_wing import heun_max_step_s, heun_spectral_radius
        act = plant.actuator
        if heun_spectral_radius(act.wn_rad_s, act.zeta, dt_s) > 1.0:    # the limit, by bisection,
            max_dt_s = heun_max_step_s(act.wn_rad_s, act.zeta)          # only for the message
            raise ValueError(
                f"{dt_s:g} s is too long a step for the wing's elevon actuator (plant.actuator."
                f"wn_rad_s {act.wn_rad_s:g}, zeta {act.zeta:g}): the aircraft steps it with explicit "
                f"Heun, which diverges at wn dt_s = {act.wn_rad_s * dt_s:.3g}; it is stable below "
                f"dt_s = {max_dt_s:.4g} s (wn dt_s {act.wn_rad_s * max_dt_s:.3g}; the shipped "
                f"scenarios fly 0.0025 s)")
        return dt_s

    @model_validator(mode="after")
    def _one_adaptive_law(self):
        enabled = [name for name in ADAPTIVE_SECTIONS if getattr(self, name).enabled]
        if len(enabled) > 1:
            raise ValueError(f"{' and '.join(f'{n}.enabled' for n in enabled)} are both true: "
                             "enable one adaptive law (the others fly as their own scenarios)")
        return self

    @property
    def adaptive(self):
        """The enabled adaptive law's section (:data:`ADAPTIVE_SECTIONS`), or None (baseline)."""
        return next((getattr(self, name) for name in ADAPTIVE_SECTIONS
                     if getattr(self, name).enabled), None)

    @model_validator(mode="after")
    def _step_fits(self):
        if self.dt_s > self.duration_s:
            raise ValueError("dt_s must not exceed duration_s")
        if isinstance(self.command, list) and not self.command:
            raise ValueError("command: an empty list: give one command per controlled output")
        if self.duration_s / self.dt_s > MAX_STEPS:
            raise ValueError(f"duration_s / dt_s = {self.duration_s / self.dt_s:.3g} steps; at most "
                             f"{MAX_STEPS} steps fit in memory (bench.config.scenario.MAX_STEPS): shorten "
                             f"duration_s or lengthen dt_s")
        nyquist_rad_s = math.pi / self.dt_s
        for key, command in self.keyed_commands():
            # At or above the step's Nyquist frequency the sampled command is an alias of a slower
            # one (at 2 pi / dt_s a sine is sampled as its offset): the run flies a command that
            # was never asked for, or none.
            if isinstance(command, SineConfig) and command.frequency_rad_s >= nyquist_rad_s:
                raise ValueError(f"{key}.frequency_rad_s = {command.frequency_rad_s:g} rad/s is at or above "
                                 f"the Nyquist frequency pi / dt_s = {nyquist_rad_s:.4g} rad/s of dt_s "
                                 f"{self.dt_s:g} s: sampled at that step the sine is an alias of a slower "
                                 f"one; lower it or shorten dt_s")
            if isinstance(command, SquareWaveConfig) and 0.5 * command.period_s < self.dt_s:
                raise ValueError(f"{key}.period_s = {command.period_s:g} s changes level more than once "
                                 f"a step (dt_s = {self.dt_s:g} s): sampled at that step the square wave "
                                 f"is an alias; make period_s at least {2.0 * self.dt_s:g} s")
            if isinstance(command, SquareWaveConfig):
                transitions = max(0.0, self.duration_s - command.start_s) / (0.5 * command.period_s)
                if transitions > MAX_COMMAND_TRANSITIONS:
                    raise ValueError(f"command: a square wave of period_s {command.period_s:g} over "
                                     f"duration_s {self.duration_s:g} has {transitions:.3g} transitions; "
                                     f"at most {MAX_COMMAND_TRANSITIONS} "
                                     f"(bench.config.scenario.MAX_COMMAND_TRANSITIONS)")
        if self.uncertainty.transport_delay_s >= self.duration_s:
            raise ValueError(f"uncertainty.transport_delay_s = {self.uncertainty.transport_delay_s:g} s is "
                             f"at or beyond the run's end (duration_s = {self.duration_s:g} s): no "
                             f"command would reach the plant, which would fly open loop")
        if isinstance(self.controller, AlphaAutopilotConfig):
            # the inverting q loop closes at 1/tau_q = 2 zeta omega_n (Eq. 48); at or above the
            # step's Nyquist frequency no sampled loop follows it (omega_n 1e150 reached numpy as
            # "Array must not contain infs or NaNs")
            q_loop_rad_s = self.controller.q_loop_rad_s
            if q_loop_rad_s >= nyquist_rad_s:
                raise ValueError(f"controller: the q loop's bandwidth 1/tau_q = 2 zeta omega_n = {q_loop_rad_s:.4g} "
                                 f"rad/s (omega_n_rad_s {self.controller.omega_n_rad_s:g}, zeta "
                                 f"{self.controller.zeta:g}) is at or above the Nyquist frequency pi / dt_s = "
                                 f"{nyquist_rad_s:.4g} rad/s of dt_s {self.dt_s:g} s: no loop sampled at that "
                                 f"step can be that fast; lower omega_n_rad_s or zeta, or shorten dt_s")
        flies = CONTROLLER_PLANTS.get(self.controller.type)
        if flies is not None and self.plant.type not in flies:
            raise ValueError(f"controller {self.controller.type!r} cannot fly plant {self.plant.type!r} "
                             f"(it flies {', '.join(flies)})")
        if self.controller.type == "alpha_autopilot" and self.plant.type == "jsbsim":
            problem = self.plant.alpha_autopilot_problem()
            if problem is not None:
                raise ValueError(problem)
        return self

    @property
    def n_steps(self) -> int:
        return int(round(self.duration_s / self.dt_s))

    def flies_like(self, other: "Scenario") -> bool:
        """Whether ``other`` flies the same run: every field equal but those that only
        describe it (:data:`DESCRIPTIVE_FIELDS`).  Runs are deterministic, so the two
        write the same log, but for its names."""
        return (self.model_dump(exclude=set(DESCRIPTIVE_FIELDS))
                == other.model_dump(exclude=set(DESCRIPTIVE_FIELDS)))


    @property
    def commands(self) -> tuple:
        """The command section as a tuple of signal configs, one per controlled output."""
        return tuple(self.command) if isinstance(self.command, list) else (self.command,)

    def keyed_commands(self) -> list[tuple[str, Any]]:
        """``(key, signal config)`` per command: ``command``, or ``command[i]`` of a list."""
        if not isinstance(self.command, list):
            return [("command", self.command)]
        return [(f"command[{i}]", c) for i, c in enumerate(self.command)]

    def idle_commands(self) -> list[str]:
        """What of the command never moves in this run: one sentence per command whose first
        transition starts at or after ``duration_s``, or whose amplitude (and a sine's offset) is
        0 (the run then holds trim: a deliberate hold-trim check, or a shortened run that left its
        command behind)."""
        out = []
        for key, command in self.keyed_commands():
            start_s = getattr(command, "start_s", None)
            if command.amplitude == 0.0 and getattr(command, "offset", 0.0) == 0.0:
                what = "amplitude and offset are" if isinstance(command, SineConfig) else "amplitude is"
                out.append(f"{key}.{what.replace(' and ', ' and ' + key + '.')} 0: that command never "
                           f"moves in this run")
            elif start_s is not None and start_s >= self.duration_s:
                out.append(f"{key}.start_s = {start_s:g} s is at or after the run's end (duration_s = "
                           f"{self.duration_s:g} s): that command never moves in this run")
        return out

    def rounded_duration(self) -> list[str]:
        """A sentence if ``duration_s`` is not a whole number of ``dt_s`` steps: the runner flies
        the nearest whole number (:func:`bench.sim.runner.run_closed_loop`), so the run ends
        earlier or later than written (0.004 s at a 2.5-ms step flies 0.005 s)."""
        steps = self.duration_s / self.dt_s
        if abs(steps - round(steps)) <= 1e-9 * max(1.0, steps):
            return []
        flown_s = round(steps) * self.dt_s
        return [f"duration_s = {self.duration_s:g} s is {steps:.4g} steps of dt_s = {self.dt_s:g} s, not a "
                f"whole number: the run flies {round(steps)} steps, {flown_s:g} s"]

    def inert_keys(self, keys) -> list[str]:
        """Which of the dotted ``keys`` (``--set`` or a sweep's) change nothing in this run: a
        key of an adaptive law's section (:data:`ADAPTIVE_SECTIONS`) whose law is not enabled,
        its ``enabled`` aside.  One sentence per law."""
        by_law: dict[str, list[str]] = {}
        for key in keys:
            section, _, rest = str(key).partition(".")
            if section in ADAPTIVE_SECTIONS and rest != "enabled" and not getattr(self, section).enabled:
                by_law.setdefault(section, []).append(str(key))
        flies = self.adaptive.section if self.adaptive is not None else "no adaptive law"
        return [f"{', '.join(keys)} change{'s' if len(keys) == 1 else ''} nothing: the {law} law is not "
                f"enabled in this run ({flies if self.adaptive is None else 'it flies ' + flies})"
                for law, keys in by_law.items()]

    def build_command(self) -> CommandVector:
        """``y_c(t)`` with one signal per controlled output."""
        return CommandVector(tuple(c.build(self.duration_s) for c in self.commands))


#: The adaptive laws' sections of a scenario (at most one enabled): its fields whose type is
#: an :class:`AdaptiveLawConfig`, in field order.
ADAPTIVE_SECTIONS = tuple(name for name, f in Scenario.model_fields.items()
                          if isinstance(f.annotation, type) and issubclass(f.annotation, AdaptiveLawConfig))

#: Scenario fields that describe a run without changing what is flown
DESCRIPTIVE_FIELDS = ("description", "paper_figures", "requirements")


# -------------------------------------------------------------------------- loading
#: Sections a file gives whole: over an ``extends`` parent's they replace it, not merge into it.
#: A controller's ``matrices`` are one design (merged key by key, a static outer loop ``D_phi``
#: written over a parent's PI flew the parent's ``A_phi, B_phi, C_phi``).
WHOLE_SECTIONS = ("matrices",)


def _deep_merge(base: dict, over: Mapping) -> dict:
    """``over`` merged into a copy of ``base``, section by section.  A section whose ``type``
    changes (a jsbsim plant over a flying_wing one, say) replaces the base's section whole:
    the keys of one type mean nothing to another; so does one of :data:`WHOLE_SECTIONS`."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        old = out.get(key)
        if (isinstance(value, Mapping) and isinstance(old, dict) and key not in WHOLE_SECTIONS
                and value.get("type", old.get("type")) == old.get("type")):
            out[key] = _deep_merge(old, value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def with_yaml_suffix(path: Path) -> tuple[Path, ...]:
    """``path`` with ``.yaml`` added when its name has no suffix, else nothing: the last
    candidate of a file named as the shipped ones are (``simple_augmented``), without it."""
    return () if path.suffix or not path.name else (path.with_name(path.name + ".yaml"),)


def resolve_path(name: str | Path) -> Path:
    """A scenario path as given, or a shipped scenario's name (``simple_augmented``), or last
    the path given with ``.yaml`` added (``my/wing`` for ``my/wing.yaml``, as a shipped name
    is given without it)."""
    p = Path(name)
    if p.is_dir():
        raise ScenarioError(f"{name}: is a directory, not a scenario file")
    if p.exists():
        return p
    for candidate in (SCENARIO_DIR / p, SCENARIO_DIR / f"{p}.yaml", *with_yaml_suffix(p)):
        if candidate.is_dir():
            raise ScenarioError(f"{candidate}: is a directory, not a scenario file")
        if candidate.exists():
            return candidate
    import difflib
    near = difflib.get_close_matches(p.stem, sorted(f.stem for f in SCENARIO_DIR.glob("*.yaml")), n=3)
    hint = (f"; did you mean {', '.join(near[:-1]) + ' or ' if len(near) > 1 else ''}{near[-1]}? "
            "('bench list' shows them all)" if near else "")
    raise ScenarioError(f"{name}: no such scenario file (nor a shipped scenario of that name in "
                        f"{SCENARIO_DIR}){hint}")


@functools.lru_cache(maxsize=64)
def _parsed_text(text: str) -> Any:
    """:func:`parse_yaml` of ``text``, kept: a sweep reads the same base scenarios case after
    case.  Callers get a deep copy (:func:`load_yaml_mapping`); off within
    :func:`controllers.design_memo.reuse` ``(False)``."""
    return parse_yaml(text)


def load_yaml_mapping(path: Path, error: type[ScenarioError] = ScenarioError) -> dict:
    """The top-level mapping of a YAML file (empty file: ``{}``); ``error`` names the file.
    The file is read each time; text read before is not parsed again."""
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot be read: {exc.strerror}") from None
    if b"\0" in raw:
        raise error(f"{path}: is a binary file, not a YAML text file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text (byte {exc.start}: {raw[exc.start:exc.start + 1]!r}); "
                    f"save it as UTF-8") from None
    try:
        data = copy.deepcopy(_parsed_text(text)) if reuse_enabled() else parse_yaml(text)
    except YAMLError as exc:
        raise error(f"{path}: not valid YAML: {describe_error(exc, text)}") from None
    except RecursionError:
        raise error(f"{path}: YAML nested too deeply") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise error(f"{path}: expected a mapping of keys at the top level, got {type(data).__name__}")
    return data


def read_mapping(path: Path, _seen: tuple[Path, ...] = ()) -> dict:
    """The raw mapping of a scenario file with its ``extends`` chain merged."""
    path = path.resolve()
    if path in _seen:
        raise ScenarioError(f"{path}: 'extends' forms a cycle")
    data = load_yaml_mapping(path)
    other = wrong_kind(data, str(path), "scenario") if _seen else None
    if other:                     # a parent that is a sweep (requirements, failure set) file
        raise ScenarioError(f"{_seen[-1]}: key 'extends': {other}")
    parents = data.pop("extends", None)
    if parents is None:
        return data
    if isinstance(parents, str):
        parents = [parents]
    if not isinstance(parents, list) or not parents or not all(isinstance(p, str) for p in parents):
        raise ScenarioError(f"{path}: key 'extends': expected a file name or a list of file names, "
                            f"got {parents!r}")
    merged: dict = {}
    for parent in parents:                      # in order: a later parent wins over an earlier one
        parent_path = _extends_path(parent, path).resolve()
        inherited = read_mapping(parent_path, _seen + (path,))
        if parent_path.parent != path.parent:
            inherited = _paths_beside(inherited, parent_path)
        merged = _deep_merge(merged, inherited)
    return _deep_merge(merged, data)


def _paths_beside(data: dict, written_in: Path) -> dict:
    """``data`` (a mapping read from ``written_in``) with its relative file paths
    (``plant.model``, ``controller.matrices``) made absolute beside ``written_in``: a path
    means what it meant in the file that wrote it, whichever file extends that one."""
    from bench.config.jsbsim import model_beside     # (the JSBSim schema loads when needed)
    out = dict(data)
    for section, key, beside in (("plant", "model", model_beside),
                                 ("controller", "matrices", matrix_file_beside)):
        block = out.get(section)
        if isinstance(block, dict) and isinstance(block.get(key), str):
            out[section] = {**block, key: beside(block[key], written_in)}
    return out


def _extends_path(parent: str, child: Path) -> Path:
    """``extends: x``: the file ``x`` beside ``child``, else the shipped scenario named ``x``,
    else ``x.yaml`` beside ``child`` (a name without its suffix, as a shipped one is written)."""
    beside = child.parent / parent
    if beside.is_file():
        return beside
    for candidate in (SCENARIO_DIR / parent, SCENARIO_DIR / f"{parent}.yaml", *with_yaml_suffix(beside)):
        if candidate.is_file():
            return candidate
    raise ScenarioError(f"{child}: key 'extends': no file {parent!r} beside it, nor a shipped "
                        f"scenario of that name in {SCENARIO_DIR}")


def parse_override(text: str) -> tuple[list[str], Any]:
    """``"nn.gamma1=50"`` -> ``(["nn", "gamma1"], 50)`` (the value parsed as YAML)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ScenarioError(f"--set {text!r}: expected KEY=VALUE, e.g. nn.gamma1=50")
    parts = key.strip().split(".")
    if not all(parts) or any(p != p.strip() for p in parts):
        raise ScenarioError(f"--set {text!r}: the key {key.strip()!r} has an empty or spaced part (a "
                            f"leading, trailing, doubled or spaced '.'); expected dotted names, e.g. "
                            f"nn.gamma1=50")
    try:
        parsed = parse_yaml(value) if value.strip() else None
    except YAMLError:
        parsed = value
    return key.strip().split("."), parsed


def apply_overrides(data: dict, overrides: Sequence[str] | Mapping[str, Any], source: str) -> dict:
    """Set dotted keys in a copy of ``data``; ``overrides`` as ``["k.j=v"]`` or ``{"k.j": v}``.

    A mapping given for a key that holds one is merged into it as ``extends`` merges a file's
    sections (:func:`_deep_merge`: a new ``type`` or a :data:`WHOLE_SECTIONS` key replaces it);
    any other value replaces the key's."""
    out = copy.deepcopy(data)
    items = ([parse_override(o) for o in overrides] if not isinstance(overrides, Mapping)
             else [(k.split("."), v) for k, v in overrides.items()])
    for keys, value in items:
        if keys[0] == "extends":
            raise ScenarioError(f"{source}: override {'.'.join(keys)}: 'extends' is read from the file, "
                                f"before any override applies; write a scenario file that extends "
                                f"the one you want")
        node = out
        for i, k in enumerate(keys[:-1]):
            child = node.get(k)
            if child is None:
                child = node[k] = {}
            if not isinstance(child, dict):
                dotted = ".".join(keys[:i + 1])
                whole = (f"; it is a list: set it whole, e.g. {dotted}=[...]" if isinstance(child, list)
                         else "")
                raise ScenarioError(f"{source}: override {'.'.join(keys)}: {dotted!r} is not a section{whole}")
            node = child
        last = keys[-1]
        if isinstance(value, Mapping) and isinstance(node.get(last), dict):
            # a section given whole merges as in a file that extends this one: nn={gamma1: 5}
            # keeps the section's enabled: true (it flew the baseline, its law dropped)
            node[last] = _deep_merge({last: node[last]}, {last: value})[last]
        else:
            node[last] = value
    return out


#: How pydantic names the member of a union (not a tagged one) in an error's location: its
#: type, ``str``, ``float``, ``dict[str,str]``, ``tuple[float, ...]``, ``function-after[...]``.
_UNION_MEMBER = re.compile(r"^(?:str|int|float|bool|none|bytes|[a-z][a-z_-]*\[.*\])$")


def validation_problems(exc: ValidationError) -> list[tuple[str, str, str]]:
    """``(dotted key, what was expected, " (got ...)")`` of each problem of ``exc``, the key
    without pydantic's union tags, a fixed-length list short of entries one problem on the list,
    and a value no member of a union takes one problem at the union's key (pydantic gives one
    per member, at keys such as ``base.str`` and ``base.dict[str,str]``)."""
    out = []
    errors, short = [], {}
    for err in exc.errors():
        parts = tuple(p for p in err["loc"] if not (isinstance(p, str) and p in _UNION_TAGS))
        member = next((i for i, p in enumerate(parts) if isinstance(p, str) and _UNION_MEMBER.match(p)), None)
        union_at = None if member is None else ".".join(str(p) for p in parts[:member])
        if member is not None:
            parts = parts[:member] + parts[member + 1:]
        if (err["type"] == "missing" and parts and isinstance(parts[-1], int)
                and isinstance(err.get("input"), list)):
            # a fixed-length list with entries missing (pydantic: one error per entry): one
            # line on the list, saying how many it needs
            if parts[:-1] not in short:
                errors.append((parts[:-1], err, union_at))
            short[parts[:-1]] = max(short.get(parts[:-1], 0), parts[-1] + 1)
        else:
            errors.append((parts, err, union_at))
    unions: dict[str, list[tuple[str, str, str]]] = {}
    for parts, err, union_at in errors:
        of_key = bool(parts) and parts[-1] == "[key]"    # the mapping's key, not its value
        if of_key:
            parts = parts[:-1]
        loc = ".".join(str(p) for p in parts)
        msg = {"extra_forbidden": "unknown key", "missing": "required key is missing",
               "tuple_type": "expected a list (one '- ' item per entry)",
               "list_type": "expected a list (one '- ' item per entry)"}.get(err["type"], err["msg"])
        if msg.startswith("Value error, "):   # our validators' messages say what was wrong
            msg = msg[len("Value error, "):]
        value = err.get("input")
        if parts in short and err["type"] == "missing":
            msg = f"expected {short[parts]} entries, got {len(value)}"
            got = f" ({value!r})"
        elif err["type"] == "too_long" and "max_length" in err.get("ctx", {}):
            msg = f"expected at most {err['ctx']['max_length']} entries, got {err['ctx']['actual_length']}"
            got = ""
        elif err["type"] in ("missing", "extra_forbidden"):
            got = ""
        elif isinstance(value, (dict, list)):   # a whole section as "got" is noise; its kind is
            # not where a type was wrong (pydantic's "<kind>_type" errors; the messages of our
            # validators say the rest themselves)
            got = ("" if not err["type"].endswith("_type")
                   else " (got a mapping)" if isinstance(value, dict) else " (got a list)")
        elif isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10 ** 16:
            digits = str(abs(value))      # (a float of it may overflow)
            got = f" (got {'-' if value < 0 else ''}{digits[0]}.{digits[1:6]}e+{len(digits) - 1}, a whole number)"
        else:
            got = f" (got {value!r})"
        if of_key:
            msg = f"the key itself: {msg}"
        if union_at is None:
            out.append((loc, msg, got))
            continue
        if union_at not in unions:
            unions[union_at] = []
            out.append((union_at, None, None))        # rendered below, once every member is in
        unions[union_at].append((loc[len(union_at):].lstrip("."), msg, got))
    return [(loc, *(_union_problem(unions[loc]) if msg is None else (msg, got))) for loc, msg, got in out]


def _union_problem(pieces: list[tuple[str, str, str]]) -> tuple[str, str]:
    """One ``(what was expected, " (got ...)")`` of the problems ``(key below the union, what,
    got)`` of each member of a union: ``Input should be a valid string, or a valid dictionary``."""
    at = [(m, g) for rel, m, g in pieces if not rel]
    texts = []
    if at and len({g for _, g in at}) == 1:
        first, *others = [m for m, _ in at]
        lead = "Input should be "
        texts.append(", or ".join([first] + [m[len(lead):] if first.startswith(lead) and m.startswith(lead)
                                             else m for m in others]) + at[0][1])
    else:
        texts += [f"{m}{g}" for m, g in at]
    texts += [f"at {rel!r}: {m}{g}" for rel, m, g in pieces if rel]
    return "; or ".join(texts), ""


def format_validation(exc: ValidationError, source: str, set_by: Mapping[str, str] | None = None) -> str:
    """One line per problem: ``<source>: key '<dotted.key>': <what was expected> (got ...)``.

    ``set_by`` maps a dotted key to the override that set it (``--set nn.k_z=5``): a
    problem at or below that key names the override as its source, not the file.
    """
    lines = []
    for loc, msg, got in validation_problems(exc):
        setter = next((v for k, v in (set_by or {}).items() if loc == k or loc.startswith(k + ".")), None)
        within = [v for k, v in (set_by or {}).items() if loc and k.startswith(loc + ".")]
        if setter is not None:     # the user's override, not the file, holds this value
            lines.append(f"{setter}: key '{loc}': {msg}{got} (scenario {Path(source).name})")
        elif within:               # the section is the file's and the overrides' together
            lines.append(f"{source}: key '{loc}': {msg}{got} (with {', '.join(within)})")
        else:
            lines.append(f"{source}: key '{loc or '(top level)'}': {msg}{got}")
    return "\n".join(lines)


def _union_tags() -> set[str]:
    """The ``type`` tags of every tagged section, which pydantic puts in error locations."""
    from typing import get_args
    tags: set[str] = set()
    for union in (PlantConfig, ControllerConfig, CommandConfig):
        members = get_args(union)[0]
        for member in (get_args(members) or (members,)):
            tags.update(get_args(member.model_fields["type"].annotation))
    return tags


_UNION_TAGS = _union_tags() | {"one command", "list of commands"}


def validate(data: Mapping, source: str, scenario_file: Path | None = None,
             set_by: Mapping[str, str] | None = None) -> Scenario:
    """Validate a merged mapping; raise :class:`ScenarioError` with every problem found.

    ``scenario_file`` (validation context) is what relative paths inside sections are relative to;
    ``set_by`` as in :func:`format_validation`.
    """
    try:
        return Scenario.model_validate(data, context={"scenario_file": scenario_file})
    except ValidationError as exc:
        other = (wrong_kind(data, source, "scenario") or _fragment(data, source, scenario_file)
                 or (f"{source}: no keys (an empty file, comments only, or extends of empty files): a "
                     f"scenario gives {', '.join(REQUIRED_KEYS)}, or extends one that does" if not data else None))
        raise ScenarioError(other or format_validation(exc, source, set_by)) from None


#: The keys a scenario must give (itself or by ``extends``), as its schema requires them.
REQUIRED_KEYS = tuple(name for name, f in Scenario.model_fields.items() if f.is_required())


#: What a whole scenario has and a fragment (scenarios/aircraft/*.yaml: a plant mapping that
#: scenarios extend) has none of
RUN_KEYS = ("controller", "command", "duration_s", "dt_s")


def _fragment(data: Mapping, source: str, path: Path | None = None) -> str | None:
    """One line for a scenario fragment flown on its own (a ``plant`` and none of
    :data:`RUN_KEYS`), or None; ``path`` is the fragment's file (default: ``source``, which a
    sweep words as its own file and base)."""
    if "plant" not in data or any(key in data for key in RUN_KEYS):
        return None
    path = Path(source) if path is None else Path(path)
    shipped = path.is_relative_to(SCENARIO_DIR)
    named = path.relative_to(SCENARIO_DIR) if shipped else path
    return (f"{source}: a scenario fragment (a plant, no {', '.join(RUN_KEYS)}), not a whole "
            f"scenario: fly a scenario that extends it and adds those, e.g. "
            f"'extends: [flying_wing_300_baseline.yaml, {named}]'")


def load_scenario(name: str | Path, overrides: Sequence[str] | Mapping[str, Any] = ()) -> tuple[Scenario, dict]:
    """Load, merge, override and validate a scenario.

    Returns
    -------
    scenario : Scenario
    resolved : dict
        The mapping actually flown (after ``extends`` and overrides), for the log's metadata.
    """
    path = resolve_path(name)
    data = apply_overrides(read_mapping(path), overrides, str(path))
    return validate(data, str(path), path, override_sources(overrides)), data


class PlantSection(StrictModel):
    """The ``plant`` section alone, for what needs only the aircraft (``bench trim --scenario``):
    a whole scenario's, or a fragment's (``scenarios/aircraft/*.yaml``)."""

    plant: PlantConfig


def load_plant(name: str | Path, overrides: Sequence[str] | Mapping[str, Any] = (),
               values: Mapping[str, Any] | None = None,
               set_by: Mapping[str, str] | None = None) -> tuple[PlantSection, dict]:
    """Read a scenario or a fragment (``extends`` followed), apply ``overrides`` (``--set``
    strings or a mapping) and then ``values`` (dotted key -> value), and validate its
    ``plant`` section alone; the rest of the file is not looked at.

    Returns the validated section and the merged mapping.  ``set_by``, as in
    :func:`format_validation`, names how a key was given (default: as ``--set``).

    Raises
    ------
    ScenarioError
        Naming the file and the ``plant.`` key.
    """
    path = resolve_path(name)
    data = apply_overrides(read_mapping(path), overrides, str(path))
    if values:
        data = apply_overrides(data, dict(values), str(path))
    try:
        return (PlantSection.model_validate({"plant": data.get("plant")}, context={"scenario_file": path}),
                data)
    except ValidationError as exc:
        raise ScenarioError(format_validation(exc, str(path), {**override_sources(overrides),
                                                               **(set_by or {})})) from None


def override_sources(overrides: Sequence[str] | Mapping[str, Any]) -> dict[str, str]:
    """Dotted key -> how the user set it: ``--set nn.k_z=5`` (command line) or ``override 'nn.k_z'``."""
    if isinstance(overrides, Mapping):
        return {str(k): f"override {k!r}" for k in overrides}
    return {".".join(parse_override(o)[0]): f"--set {o} (command line)" for o in overrides}
