"""Scenarios are data: TOML files in ``scenarios/``, validated into dataclasses here.

A scenario names its plant and holds one section per concern::

    name, description, plant = "welding" | "rover", seed, base (another scenario to extend)
    [welding]     sample period, torch limits, initial output, noise     (welding plant)
    [[phases]]    set-point segments: name, duration_s, start, end       (welding plant)
    [terrain]     kind, transition_m, [[terrain.segments]] length_m/grade (rover)
    [speed]       target_mps, ramp_s                                      (rover)
    [rover]       timestep_s, payload_kg, robot (.xml | .urdf), wheel overrides (rover)
    [noise]       velocity_std                                            (rover)
    [hybrid]      kp, kd of the hybrid PD + feedforward structure         (rover)
    [controller]  name, the RC-SMFLC parameters, and one sub-table per baseline
    [metrics]     band_abs | band_rel

``--set KEY=VALUE`` overrides any field by its dotted key before validation, so an override
is checked exactly like the file.
"""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from . import controller as controllers
from .config import ConfigError, build, require
from .rc_smflc import RCParams

ROOT = Path(__file__).resolve().parent.parent
SCENARIO_DIR = ROOT / "scenarios"
RC_FAMILY = ("rcsmflc", "rcsmflc-faithful")


@dataclass
class WeldingSection:
    """The welding plant: sample period (s), torch power limits (kW), initial output (K/s)."""

    sample_period_s: float = 0.01
    u_min: float = 0.0
    u_max: float = 10.0
    y0: float = 0.0
    noise_std: float = 0.0

    def validate(self) -> None:
        require(self.sample_period_s > 0, "sample_period_s", f"must be > 0, got {self.sample_period_s}")
        require(self.u_min < self.u_max, "u_min", f"must be < u_max, got {self.u_min} >= {self.u_max}")
        require(self.noise_std >= 0, "noise_std", "must be >= 0")


@dataclass
class Phase:
    """One set-point segment: from ``start`` (default: the previous end) to ``end``."""

    name: str = ""
    duration_s: float = 1.0
    end: float = 0.0
    start: float | None = None

    def validate(self) -> None:
        require(self.duration_s > 0, "duration_s", f"must be > 0, got {self.duration_s}")


@dataclass
class Segment:
    """A terrain segment: horizontal length (m) and grade dz/dx (fraction)."""

    length_m: float = 10.0
    grade: float = 0.0
    name: str = ""

    def validate(self) -> None:
        require(self.length_m > 0, "length_m", f"must be > 0, got {self.length_m}")


@dataclass
class TerrainSection:
    """Terrain from a grade profile; ``kind`` "segments" (exact grades) or "heightfield"."""

    kind: Literal["segments", "heightfield"] = "segments"
    transition_m: float = 2.0
    segments: list[Segment] = field(default_factory=list)
    rolling: bool = False
    rolling_length_m: float = 300.0
    rolling_max_grade: float = 0.08
    roughness_m: float = 0.0

    def validate(self) -> None:
        require(self.transition_m >= 0, "transition_m", "must be >= 0")
        require(self.rolling or len(self.segments) > 0, "segments", "must list at least one segment")
        require(self.rolling_length_m > 0, "rolling_length_m", "must be > 0")
        require(self.roughness_m >= 0, "roughness_m", "must be >= 0")


@dataclass
class SpeedSection:
    """Desired speed: ramps from 0 to ``target_mps`` over ``ramp_s`` (feedforward uses the slope)."""

    target_mps: float = 4.2
    ramp_s: float = 3.0

    def validate(self) -> None:
        require(self.target_mps > 0, "target_mps", "must be > 0")
        require(self.ramp_s > 0, "ramp_s", f"must be > 0, got {self.ramp_s}")


@dataclass
class RoverSection:
    """The rover plant: physics timestep (s), payload the controller does not know (kg), the
    robot (an MJCF ``.xml`` or a ``.urdf``, relative to the checkout), and for a URDF the
    wheels' radius (m; 0 = from their collision geometry) and joints (empty = detected)."""

    timestep_s: float = 0.002
    payload_kg: float = 0.0
    robot: str = "models/rover.xml"
    wheel_radius_m: float = 0.0
    wheels: list[str] = field(default_factory=list)
    max_duration_s: float = 0.0

    def validate(self) -> None:
        require(self.timestep_s > 0, "timestep_s", f"must be > 0, got {self.timestep_s}")
        require(self.payload_kg >= 0, "payload_kg", f"must be >= 0, got {self.payload_kg}")
        require(self.max_duration_s >= 0, "max_duration_s", "must be >= 0 (0 = from the profile)")
        require(self.wheel_radius_m >= 0, "wheel_radius_m", "must be >= 0 (0 = from the URDF)")


@dataclass
class NoiseSection:
    """Measurement noise: Gaussian std of the measured speed (m/s), seeded."""

    velocity_std: float = 0.0

    def validate(self) -> None:
        require(self.velocity_std >= 0, "velocity_std", f"must be >= 0, got {self.velocity_std}")


@dataclass
class HybridSection:
    """Gains of the hybrid structure, eqs. (52)-(55): Kp (1/s) and Kd (dimensionless), and the
    low-pass time constants (s) on the error rate (Kd) and on the speed the PD term sees."""

    kp: float = 10.0
    kd: float = 0.0
    derivative_filter_s: float = 0.05
    speed_filter_s: float = 0.02

    def validate(self) -> None:
        require(self.kp > 0, "kp", "must be > 0")
        require(self.kd >= 0, "kd", "must be >= 0")
        require(self.speed_filter_s >= 0, "speed_filter_s", "must be >= 0")
        require(self.derivative_filter_s >= 0, "derivative_filter_s", "must be >= 0")


@dataclass
class MetricsSection:
    """Settling band: absolute (output units) or relative to the set-point magnitude."""

    band_abs: float | None = None
    band_rel: float = 0.02

    def validate(self) -> None:
        require(self.band_abs is None or self.band_abs > 0, "band_abs", "must be > 0")
        require(self.band_rel > 0, "band_rel", "must be > 0")


@dataclass
class Scenario:
    """A validated scenario."""

    name: str = ""
    description: str = ""
    plant: Literal["welding", "rover"] = "welding"
    seed: int = 0
    welding: WeldingSection = field(default_factory=WeldingSection)
    phases: list[Phase] = field(default_factory=list)
    terrain: TerrainSection = field(default_factory=lambda: TerrainSection(rolling=True))
    speed: SpeedSection = field(default_factory=SpeedSection)
    rover: RoverSection = field(default_factory=RoverSection)
    noise: NoiseSection = field(default_factory=NoiseSection)
    hybrid: HybridSection = field(default_factory=HybridSection)
    controller: dict = field(default_factory=dict)
    metrics: MetricsSection = field(default_factory=MetricsSection)

    def validate(self) -> None:
        if self.plant == "welding":
            require(len(self.phases) > 0, "phases", "must list at least one phase")
        _check_controller(self.controller)

    @property
    def controller_name(self) -> str:
        return self.controller.get("name", "rcsmflc")

    def controller_params(self, name: str | None = None) -> dict:
        """Raw parameters of controller ``name`` (default: the scenario's)."""
        name = name or self.controller_name
        if name in RC_FAMILY:
            return {k: v for k, v in self.controller.items() if k in _rc_keys()}
        return dict(self.controller.get(name, {}))


def _rc_keys() -> set[str]:
    return set(RCParams.__dataclass_fields__)


def _check_controller(section: dict) -> None:
    """Validate every key of ``[controller]``: RC parameters flat, baselines as sub-tables."""
    if not isinstance(section, dict):
        raise ConfigError("controller: expected a table")
    names = controllers.names()
    name = section.get("name", "rcsmflc")
    if not isinstance(name, str):
        raise ConfigError(f"controller.name: expected a string, got {name!r}")
    controllers.get(name)
    allowed = {"name"} | _rc_keys() | set(names)
    for key, value in section.items():
        if key not in allowed:
            raise ConfigError(f"unknown key controller.{key} (allowed: {', '.join(sorted(allowed))})")
        if key in names and key not in RC_FAMILY:
            build(controllers.get(key).Params, value, f"controller.{key}")
    build(RCParams, {k: v for k, v in section.items() if k in _rc_keys()}, "controller")


# -- loading ------------------------------------------------------------------------------------
def builtin() -> dict[str, Path]:
    """Built-in scenario names and their files."""
    return {p.stem: p for p in sorted(SCENARIO_DIR.glob("*.toml"))}


def load_raw(ref: str) -> tuple[dict, Path]:
    """The TOML mapping of a built-in name or a path to a ``.toml`` file."""
    known = builtin()
    path = known.get(ref)
    if path is None:
        path = Path(ref)
        if not (path.suffix == ".toml" or path.exists()):
            raise ConfigError(f"scenario: unknown scenario {ref!r} (built-in: {', '.join(known)})")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"scenario: cannot read {path}: {exc.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"scenario: {path} is not valid TOML: {exc}") from None
    data.setdefault("name", path.stem)
    base = data.pop("base", None)
    if base is not None:
        # ``base = "other"``: start from another scenario's data, this file's tables win.
        if not isinstance(base, str) or base == data["name"]:
            raise ConfigError(f"base: expected another scenario's name, got {base!r}")
        parent, _ = load_raw(base)
        data = _merge(parent, data)
    return data, path


def _merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def parse_value(text: str) -> Any:
    """A ``--set`` value as TOML (numbers, booleans, strings, arrays); bare words are strings."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        low = text.strip().lower()
        if low in ("nan", "+nan", "-nan", "inf", "+inf", "-inf"):
            return float(low)
        return text


def apply_override(data: dict, assignment: str) -> None:
    """Apply ``KEY=VALUE`` with a dotted key to the raw mapping (list items by index)."""
    if "=" not in assignment:
        raise ConfigError(f"--set: expected KEY=VALUE, got {assignment!r}")
    key, text = assignment.split("=", 1)
    parts = key.strip().split(".")
    if not all(parts):
        raise ConfigError(f"--set: malformed key {key!r}")
    node: Any = data
    for i, part in enumerate(parts[:-1]):
        where = ".".join(parts[: i + 1])
        if isinstance(node, list):
            if not part.isdigit() or int(part) >= len(node):
                raise ConfigError(f"--set: {where}: no such list item")
            node = node[int(part)]
        else:
            node = node.setdefault(part, {})
        if not isinstance(node, (dict, list)):
            raise ConfigError(f"--set: {where} is not a table")
    last = parts[-1]
    if isinstance(node, list):
        if not last.isdigit() or int(last) >= len(node):
            raise ConfigError(f"--set: {key}: no such list item")
        node[int(last)] = parse_value(text)
    else:
        node[last] = parse_value(text)


def load(ref: str, overrides: list[str] | tuple[str, ...] = (), controller: str | None = None,
         seed: int | None = None, robot: str | None = None) -> Scenario:
    """Load, override and validate a scenario; raises :class:`ConfigError` on bad input.

    ``robot`` (the CLI's ``--robot``) replaces ``rover.robot`` and is for rover scenarios only.
    """
    data, _ = load_raw(ref)
    data = copy.deepcopy(data)
    for assignment in overrides:
        apply_override(data, assignment)
    if controller is not None:
        data.setdefault("controller", {})["name"] = controller
    if seed is not None:
        data["seed"] = seed
    if robot is not None:
        if data.get("plant", "welding") != "rover":
            raise ConfigError(f"--robot: scenario {data['name']!r} is not a rover scenario "
                              f"(plant = {data.get('plant', 'welding')!r})")
        data.setdefault("rover", {})["robot"] = robot
    _reject_nonfinite(data, "")
    return build(Scenario, data)


def _reject_nonfinite(node: Any, where: str) -> None:
    if isinstance(node, float) and not math.isfinite(node):
        raise ConfigError(f"{where}: must be finite, got {node}")
    if isinstance(node, dict):
        for k, v in node.items():
            _reject_nonfinite(v, f"{where}.{k}" if where else k)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            _reject_nonfinite(v, f"{where}[{i}]")
