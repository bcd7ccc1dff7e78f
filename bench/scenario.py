"""Scenario files: schema, loading, ``extends``, overrides and validation.

A scenario is a YAML mapping validated against :class:`Scenario`.  Unknown
keys, wrong types, missing required keys and non-physical values are refused
with one :class:`ScenarioError` naming the file and the dotted key.

``extends: other.yaml`` (path relative to the file) starts from another
scenario and deep-merges this file's keys over it.  Overrides
(``--set nn.gamma1=50``) are applied to the merged mapping before validation,
so they obey the same rules; values are parsed as YAML (``50``, ``true``,
``[1, 2]``).
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Annotated, Any, Literal, Mapping, Sequence, Union

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from bench.commands import CommandVector, SmoothedSteps, doublet_train, square_wave
from bench.controller_matrices import StateSpaceControllerConfig
from bench.uncertainty import UncertaintyConfig, UncertaintySection

SCENARIO_DIR = Path(__file__).resolve().parent.parent / "scenarios"


class ScenarioError(ValueError):
    """A scenario that cannot be flown: the message names the file and the key."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# --------------------------------------------------------------------------- plants
class SimplePlantConfig(_Strict):
    """The simple example's plants: ``simple_nominal`` (Eq. 35) or ``simple_true`` (Eq. 38)."""

    type: Literal["simple_nominal", "simple_true"]
    x0: tuple[float, float] = (0.0, 0.0)
    state_bound: float = Field(100.0, gt=0, description="departure when |x| exceeds this")

    def build(self, dt_s: float):
        from bench.plants.simple import simple_plant
        return simple_plant(dt_s, self.type == "simple_true", self.x0, self.state_bound)


def _plant_configs() -> tuple:
    configs: list = [SimplePlantConfig]
    try:
        from bench.plants.flying_wing import FlyingWingPlantConfig
        configs.append(FlyingWingPlantConfig)
    except ImportError:  # the aircraft plant is optional until it lands
        pass
    from bench.plants.jsbsim_config import JSBSimPlantConfig
    configs.append(JSBSimPlantConfig)
    return tuple(configs)


PlantConfig = Annotated[Union[_plant_configs()], Field(discriminator="type")]


# ----------------------------------------------------------------------- controllers
class SimpleControllerConfig(_Strict):
    """PI outer loop + state feedback of the simple example (Eqs. 36-37, READING.md)."""

    type: Literal["simple_pi_state_feedback"]
    k_p: float = 7.3
    k_i: float = 2.2
    k_state: tuple[float, float] = Field((8.0, 4.0), description="u_xi = -(k0 x1 + k1 x2)")


class AlphaAutopilotConfig(_Strict):
    """The flight example's alpha autopilot (Fig. 13): inverting q loop + PI of Eq. (48),
    designed from the aircraft's linearisation at one design point, never rescheduled."""

    type: Literal["alpha_autopilot"]
    design_speed_fps: float = Field(300.0, gt=0, description="design-point airspeed, ft/s")
    design_altitude_ft: float = Field(5000.0, description="design-point altitude, ft")
    omega_n_rad_s: float = Field(3.0, gt=0, description="desired alpha-loop natural frequency")
    zeta: float = Field(0.7, gt=0, description="desired alpha-loop damping ratio")


ControllerConfig = Annotated[Union[SimpleControllerConfig, AlphaAutopilotConfig,
                                   StateSpaceControllerConfig], Field(discriminator="type")]


# ------------------------------------------------------------------------------- NN
class NNInputScaleConfig(_Strict):
    """Multipliers on each NN input group (Assumption 4); 1 keeps the controller's units."""

    bias: float = 1.0
    z: float | tuple[float, ...] = 1.0
    y_c: float = 1.0
    y_c_dot: float = 1.0
    u_ad: float = 1.0
    z_norm: float = 1.0


class NNConfig(_Strict):
    """The adaptive element (Eqs. 29-34).  ``enabled: false`` flies the baseline."""

    enabled: bool = False
    hidden_neurons: int = Field(10, ge=1)
    gamma1: float = Field(100.0, gt=0)
    gamma2: float = Field(1000.0, gt=0)
    lambda1: float = Field(0.01, ge=0)
    lambda2: float = Field(0.01, ge=0)
    k_z: float = Field(10.0, ge=0)
    k_v: float = Field(1.0, ge=0)
    z_bar: float = Field(100.0, ge=0)
    activation_potential: float = Field(1.0, gt=0)
    q_diag: tuple[float, ...] | None = Field(None, description="Lyapunov Q diagonal; default identity")
    zeta_epsilon: float = Field(0.0, ge=0, description="smoothing of zeta/||zeta|| in Eq. 31")
    learning: bool = True
    robust: bool = True
    seed: int = 0
    w1_init_scale: float = Field(0.1, ge=0)
    input_scale: NNInputScaleConfig = NNInputScaleConfig()

    @model_validator(mode="after")
    def _positive_q(self):
        if self.q_diag is not None and any(q <= 0 for q in self.q_diag):
            raise ValueError("q_diag entries must be > 0 (Q positive definite)")
        return self


# -------------------------------------------------------------------------- command
class _SmoothedCommandConfig(_Strict):
    """Fields every smoothed-step command has (units of the controlled output, s)."""

    amplitude: float
    start_s: float = Field(1.0, ge=0, description="first transition starts, s")
    rise_time_s: float = Field(1.0, gt=0, description="cosine ramp of each transition, s")


class DoubletTrainConfig(_SmoothedCommandConfig):
    type: Literal["doublet_train"]
    hold_s: float = Field(5.0, gt=0)
    period_s: float = Field(25.0, gt=0)
    count: int = Field(4, ge=1)

    def build(self, duration_s: float) -> SmoothedSteps:
        return doublet_train(self.amplitude, self.start_s, self.hold_s, self.period_s,
                             self.count, self.rise_time_s)


class SquareWaveConfig(_SmoothedCommandConfig):
    type: Literal["square_wave"]
    period_s: float = Field(20.0, gt=0)

    def build(self, duration_s: float) -> SmoothedSteps:
        return square_wave(self.amplitude, self.start_s, self.period_s, duration_s, self.rise_time_s)


CommandConfig = Annotated[Union[DoubletTrainConfig, SquareWaveConfig], Field(discriminator="type")]


# ------------------------------------------------------------------------- scenario
FigureName = Literal["response", "phase", "errors", "uncertainty", "controls", "weights", "elevon"]

class Scenario(_Strict):
    """One closed-loop run: plant + controller (+ NN) flying a command."""

    description: str = ""
    plant: PlantConfig
    controller: ControllerConfig
    nn: NNConfig = NNConfig()
    command: CommandConfig | list[CommandConfig] = Field(
        description="the command, or a list of commands (one per controlled output)")
    duration_s: float = Field(gt=0)
    dt_s: float = Field(gt=0)
    paper_figures: dict[FigureName, int] = Field(
        default_factory=dict, description="figure name -> the paper's figure number, for titles")
    uncertainty: UncertaintySection = Field(
        UncertaintyConfig(), description="delay, sensor noise, turbulence (bench/uncertainty.py)")

    @model_validator(mode="after")
    def _step_fits(self):
        if self.dt_s > self.duration_s:
            raise ValueError("dt_s must not exceed duration_s")
        if isinstance(self.command, list) and not self.command:
            raise ValueError("command: an empty list: give one command per controlled output")
        return self

    @property
    def n_steps(self) -> int:
        return int(round(self.duration_s / self.dt_s))

    @property
    def commands(self) -> tuple:
        """The command section as a tuple of signal configs, one per controlled output."""
        return tuple(self.command) if isinstance(self.command, list) else (self.command,)

    def build_command(self) -> CommandVector:
        """``y_c(t)`` with one signal per controlled output."""
        return CommandVector(tuple(c.build(self.duration_s) for c in self.commands))


# -------------------------------------------------------------------------- loading
def _deep_merge(base: dict, over: Mapping) -> dict:
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), dict):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def resolve_path(name: str | Path) -> Path:
    """A scenario path as given, or a shipped scenario's name (``simple_augmented``)."""
    p = Path(name)
    if p.exists():
        return p
    for candidate in (SCENARIO_DIR / p, SCENARIO_DIR / f"{p}.yaml"):
        if candidate.exists():
            return candidate
    raise ScenarioError(f"{name}: no such scenario file (nor a shipped scenario of that name in {SCENARIO_DIR})")


def load_yaml_mapping(path: Path, error: type[ScenarioError] = ScenarioError) -> dict:
    """The top-level mapping of a YAML file (empty file: ``{}``); ``error`` names the file."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except yaml.YAMLError as exc:
        raise error(f"{path}: not valid YAML: {exc}") from None
    except OSError as exc:
        raise error(f"{path}: cannot be read: {exc.strerror}") from None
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
    parent = data.pop("extends", None)
    if parent is not None:
        if not isinstance(parent, str):
            raise ScenarioError(f"{path}: key 'extends': expected a file name, got {parent!r}")
        data = _deep_merge(read_mapping(path.parent / parent, _seen + (path,)), data)
    return data


def parse_override(text: str) -> tuple[list[str], Any]:
    """``"nn.gamma1=50"`` -> ``(["nn", "gamma1"], 50)`` (the value parsed as YAML)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise ScenarioError(f"--set {text!r}: expected KEY=VALUE, e.g. nn.gamma1=50")
    try:
        parsed = yaml.safe_load(value) if value.strip() else None
    except yaml.YAMLError:
        parsed = value
    return key.strip().split("."), parsed


def apply_overrides(data: dict, overrides: Sequence[str] | Mapping[str, Any], source: str) -> dict:
    """Set dotted keys in a copy of ``data``; ``overrides`` as ``["k.j=v"]`` or ``{"k.j": v}``."""
    out = copy.deepcopy(data)
    items = ([parse_override(o) for o in overrides] if not isinstance(overrides, Mapping)
             else [(k.split("."), v) for k, v in overrides.items()])
    for keys, value in items:
        node = out
        for i, k in enumerate(keys[:-1]):
            child = node.get(k)
            if child is None:
                child = node[k] = {}
            if not isinstance(child, dict):
                dotted = ".".join(keys[:i + 1])
                raise ScenarioError(f"{source}: override {'.'.join(keys)}: {dotted!r} is not a section")
            node = child
        node[keys[-1]] = value
    return out


def format_validation(exc: ValidationError, source: str) -> str:
    """One line per problem: ``<source>: key '<dotted.key>': <what was expected> (got ...)``."""
    lines = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"] if not (isinstance(p, str) and p in _UNION_TAGS))
        msg = {"extra_forbidden": "unknown key", "missing": "required key is missing"}.get(
            err["type"], err["msg"])
        got = "" if err["type"] in ("missing", "extra_forbidden") else f" (got {err.get('input')!r})"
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


_UNION_TAGS = _union_tags()


def validate(data: Mapping, source: str, scenario_file: Path | None = None) -> Scenario:
    """Validate a merged mapping; raise :class:`ScenarioError` with every problem found.

    ``scenario_file`` (validation context) is what relative paths inside sections are relative to.
    """
    try:
        return Scenario.model_validate(data, context={"scenario_file": scenario_file})
    except ValidationError as exc:
        raise ScenarioError(format_validation(exc, source)) from None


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
    return validate(data, str(path), path), data
