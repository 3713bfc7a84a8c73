"""Scenarios are data: TOML files in ``scenarios/``, validated into dataclasses here.

A scenario names its plant and holds one section per concern::

    name, description, plant = "welding" | "lti" | "rover", seed, base (another scenario to
                  extend: a built-in name, or a .toml path relative to the file that names it)
    [welding]     sample period, torch limits, initial output, noise     (welding plant)
    [lti]         num, den of G(z^-1), and the [welding] fields           (lti plant)
    [[phases]]    set-point segments: name, duration_s, start, end; or kind = "sine",
                  amplitude, period_s, offset                             (welding, lti)
    [terrain]     kind, transition_m, [[terrain.segments]] length_m/grade (rover)
    [speed]       target_mps, ramp_s                                      (rover)
    [rover]       timestep_s, payload_kg, robot (.xml | .urdf), wheel overrides (rover)
    [noise]       velocity_std                                            (rover)
    [hybrid]      kp, kd of the hybrid PD + feedforward structure         (rover)
    [heading]     the heading loop: controller (its adaptive term, or "none"), lookahead_m,
                  kp, max_torque_frac, sample_period_s, and that controller's parameters
                  as in [controller]                                      (rover)
    [controller]  name, the RC-SMFLC parameters, and one sub-table per baseline
    [metrics]     band_abs | band_rel

``--set KEY=VALUE`` overrides any field by its dotted key before validation, so an override
is checked exactly like the file.  A section of the other plant is refused (it would be
ignored).  Every number has a finite physical range (the bounds below, each with its
reason), and a run at most :data:`MAX_STEPS` steps, so an accepted scenario neither
overflows nor runs for hours.

One rule for paths (``base`` and :data:`PATH_FIELDS`: ``rover.robot``, ``rover.package_paths``,
the rule bases' ``file``): a path written in a file is relative to that file's folder, a path
given on the command line (``--set``, ``--robot``) to the working directory; loading makes it
absolute, and a missing one is refused naming the folder it was taken from.  ``rover.robot``
may also be a shipped robot's name (``jackal_like``; ``rcsmflc robots``), found in the
package's own ``models/`` from anywhere.
"""

from __future__ import annotations

import copy
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Literal

from ..config import ConfigError, build, require, show
from ..plants import lti
from ..resources import DEFAULT_ROBOT_XML, MODELS_DIR, ROBOTS, SCENARIO_DIR, shipped_robot

# -- bounds: what a user of a welding cell or a ground rover can mean --------------------------
#: simulated steps per run (welding samples x ILC trials; rover physics steps up to the run's
#: time limit): the largest shipped scenario takes 61,500 (rover, time limit 123 s at 2 ms),
#: welding at most 25,000 (ILC, 10 trials of 2,500), the paper's figures 1,000-2,000 samples a
#: phase.  A million rover steps is ~20 s and ~250 MB of samples; more is a typo, not a study.
MAX_STEPS = 1_000_000
#: seed range, that of a 32-bit seed (every tool and language takes one)
MAX_SEED = 2**32 - 1
#: welding sample period, s: a microsecond (far finer than any torch controller) to a minute
SAMPLE_PERIOD_RANGE_S = (1e-6, 60.0)
#: torch power limits, kW: a welding arc is tens of kW; 1000 kW keeps u finite and y
#: (DC gain 29.7 K/s per kW) within ~3e4 K/s
MAX_ABS_POWER_KW = 1000.0
#: cooling rates (set-points, initial output, noise), K/s: real ones are at most hundreds
MAX_ABS_RATE_K_PER_S = 1e4
#: an lti plant's signals (input limits, set-points, initial output, noise) in its own
#: units: the shipped ones are tens; 1e6 keeps every product with a coefficient (at most
#: lti.MAX_ABS_COEFF = 1e6) near 1e12, far from overflow; a larger scale is a choice of units
MAX_ABS_LTI_SIGNAL = 1e6
#: rover physics timestep, s: MuJoCo's default is 2 ms (the shipped scenarios); 10 ms still
#: tracks within 0.11 m/s, 0.2 s lets the rover fly off the terrain (max |e| 47 m/s); 0.1 ms
#: is 20x finer than needed
TIMESTEP_RANGE_S = (1e-4, 0.01)
#: total terrain length, m: the shipped profiles are 230-300 m, the longest test drives 3 km.
#: The ground is built before the run: at 5 km 4 s and 270 MB (boxes), 9 s and 670 MB
#: (heightfield with roughness); at 10 km twice that, and 1e9 m never finished
MAX_TERRAIN_M = 5_000.0
#: segments of a profile: the shipped ones have 3, a 5 km rolling profile at most 334; each
#: is a box of the ground (and blend chords), built before the run
MAX_SEGMENTS = 1000
#: grade of a segment, dz/dx: 1 = 45 degrees, beyond any wheeled rover (the default one
#: climbs about 0.6); a steeper one is refused before the run by the motors' force check
MAX_ABS_GRADE = 1.0
#: a rolling profile's grade bound: half the segments' bound, so its random segments (which
#: the user never wrote) stay within what the default rover climbs empty
MAX_ROLLING_GRADE = 0.5
#: heightfield roughness (std), m: bumps beyond half a metre are boulders, not roughness
MAX_ROUGHNESS_M = 0.5
#: the ground's width across y, m: wider than any wheeled robot's track, and at most 100 m (a
#: rough heightfield has a row per 0.25 m of width: 400 rows there)
MIN_WIDTH_M, MAX_WIDTH_M = 1.0, 100.0
#: desired speed, m/s: 180 km/h is beyond any rover
MAX_SPEED_MPS = 50.0
#: payload, kg: a ton is beyond any rover this models (the default one weighs ~20 kg)
MAX_PAYLOAD_KG = 1000.0
#: measured-speed noise (std), m/s: beyond the fastest target speed it is no measurement
MAX_NOISE_MPS = MAX_SPEED_MPS
#: hybrid PD gains: Kp (1/s) 10 shipped, 1e308 overflowed to a NaN force at the first step;
#: Kd (dimensionless, 0 shipped)
MAX_KP_PER_S = 1000.0
MAX_KD = 100.0
#: sections that belong to some plants; the others ignore them, so giving them is a mistake
PLANT_SECTIONS = {"welding": ("welding", "phases"),
                  "lti": ("lti", "phases"),
                  "rover": ("terrain", "speed", "rover", "noise", "hybrid", "heading")}
#: the plants stepped one sample of a difference equation at a time (the others: MuJoCo)
DISCRETE_PLANTS = ("welding", "lti")


def _within(value: float, lo: float, hi: float, field: str, unit: str = "") -> None:
    """Require ``lo <= value <= hi``; the message states the range (units included)."""
    require(lo <= value <= hi, field, f"must be in [{show(lo)}, {show(hi)}]{unit}, got {show(value)}")


@dataclass
class WeldingSection:
    """The welding plant: sample period (s), torch power limits (kW), initial output (K/s)."""

    sample_period_s: float = 0.01
    u_min: float = 0.0
    u_max: float = 10.0
    y0: float = 0.0
    noise_std: float = 0.0

    #: bounds and units of the input (limits) and of the output (y0, noise, set-points)
    U_MAX: ClassVar[float] = MAX_ABS_POWER_KW
    U_UNIT: ClassVar[str] = " kW"
    Y_MAX: ClassVar[float] = MAX_ABS_RATE_K_PER_S
    Y_UNIT: ClassVar[str] = " K/s"

    def validate(self) -> None:
        _within(self.sample_period_s, *SAMPLE_PERIOD_RANGE_S, "sample_period_s", " s")
        _within(self.u_min, -self.U_MAX, self.U_MAX, "u_min", self.U_UNIT)
        _within(self.u_max, -self.U_MAX, self.U_MAX, "u_max", self.U_UNIT)
        require(self.u_min < self.u_max, "u_min",
                f"must be < u_max, got {show(self.u_min)} >= {show(self.u_max)}")
        _within(self.y0, -self.Y_MAX, self.Y_MAX, "y0", self.Y_UNIT)
        _within(self.noise_std, 0.0, self.Y_MAX, "noise_std", self.Y_UNIT)


@dataclass
class LTISection(WeldingSection):
    """Any discrete linear plant (:mod:`rcsmflc.plants.lti`): ``num`` and ``den`` are the
    coefficients of z^0, z^-1, ... of G(z^-1) (``den[0] = 1``), the other fields those of
    the welding plant in the plant's own units.  The coefficient checks (empty, den[0],
    order, delay, magnitude, stability unless ``allow_unstable``) are the plant's own,
    :func:`rcsmflc.plants.lti.check_coefficients`."""

    num: list[float] = field(default_factory=list)
    den: list[float] = field(default_factory=list)
    allow_unstable: bool = False

    U_MAX: ClassVar[float] = MAX_ABS_LTI_SIGNAL
    U_UNIT: ClassVar[str] = " (input units)"
    Y_MAX: ClassVar[float] = MAX_ABS_LTI_SIGNAL
    Y_UNIT: ClassVar[str] = " (output units)"

    def validate(self) -> None:
        lti.check_coefficients(self.num, self.den, self.allow_unstable)
        super().validate()
        # the plant starts at rest at y0: some input within the limits must hold it there
        g = lti.dc_gain(self.num, self.den)
        require(g != 0.0 or self.y0 == 0.0, "y0", f"must be 0: the plant's DC gain is 0, so "
                f"no input holds another output at rest, got {show(self.y0)}")
        u = lti.rest_input(self.num, self.den, self.y0)
        require(self.u_min <= u <= self.u_max, "y0",
                f"= {show(self.y0)} is held at rest by u = y0 / DC gain = {u:.6g}, outside "
                f"[u_min, u_max] = [{show(self.u_min)}, {show(self.u_max)}]")


@dataclass
class Phase:
    """One set-point segment, in the plant's output units (their range is the plant section's:
    Scenario.validate).  ``kind = "ramp"`` (default): from ``start`` (default: the previous
    end) to ``end`` (a step: start = end).  ``kind = "sine"``: ``offset + amplitude
    sin(2 pi t / period_s)``, t from the phase's start (it starts at ``offset``; no start or
    end: it ends on its curve, where the next phase starts by default)."""

    name: str = ""
    duration_s: float = 1.0
    end: float = 0.0
    start: float | None = None
    kind: Literal["ramp", "sine"] = "ramp"
    amplitude: float = 0.0
    period_s: float = 0.0
    offset: float = 0.0

    def validate(self) -> None:
        # the upper bound is the run's step cap (Scenario.validate: it needs the sample period)
        require(self.duration_s > 0, "duration_s", f"must be > 0, got {show(self.duration_s)}")
        if self.kind == "sine":
            require(self.period_s > 0, "period_s",
                    f"must be > 0 s for a sine phase, got {show(self.period_s)}")
            require(self.start is None, "start",
                    "must not be given for a sine phase: it starts at its offset")
            require(self.end == 0.0, "end",
                    "must not be given for a sine phase: it ends on its curve")
        else:
            for key in ("amplitude", "period_s", "offset"):
                require(getattr(self, key) == 0.0, key,
                        'is for a sine phase: set kind = "sine" (a ramp has start and end)')


@dataclass
class Segment:
    """A terrain segment: horizontal length (m), grade dz/dx and cross grade dz/dy (+ = the
    left side higher), fractions."""

    length_m: float = 10.0
    grade: float = 0.0
    cross_grade: float = 0.0
    name: str = ""

    def validate(self) -> None:
        require(0 < self.length_m <= MAX_TERRAIN_M, "length_m",
                f"must be in (0, {show(MAX_TERRAIN_M)}] m, got {show(self.length_m)}")
        _within(self.grade, -MAX_ABS_GRADE, MAX_ABS_GRADE, "grade", " (dz/dx; 1 = 45 degrees)")
        _within(self.cross_grade, -MAX_ABS_GRADE, MAX_ABS_GRADE, "cross_grade",
                " (dz/dy; 1 = 45 degrees)")


@dataclass
class TerrainSection:
    """Terrain from a grade profile; ``kind`` "segments" (exact grades) or "heightfield"."""

    kind: Literal["segments", "heightfield"] = "segments"
    transition_m: float = 2.0
    segments: list[Segment] = field(default_factory=list)
    rolling: bool = False
    rolling_length_m: float = 300.0
    rolling_max_grade: float = 0.08
    rolling_max_cross_grade: float = 0.0
    roughness_m: float = 0.0
    width_m: float = 10.0

    def validate(self) -> None:
        require(self.transition_m >= 0, "transition_m", "must be >= 0")
        require(MIN_WIDTH_M <= self.width_m <= MAX_WIDTH_M, "width_m",
                f"must be in [{show(MIN_WIDTH_M)}, {show(MAX_WIDTH_M)}] m, got {show(self.width_m)}")
        require(self.rolling or len(self.segments) > 0, "segments", "must list at least one segment")
        if self.rolling:
            require(0 < self.rolling_length_m <= MAX_TERRAIN_M, "rolling_length_m",
                    f"must be in (0, {show(MAX_TERRAIN_M)}] m, got {show(self.rolling_length_m)}")
            _within(self.rolling_max_grade, 0.0, MAX_ROLLING_GRADE, "rolling_max_grade",
                    " (dz/dx)")
            _within(self.rolling_max_cross_grade, 0.0, MAX_ROLLING_GRADE,
                    "rolling_max_cross_grade", " (dz/dy)")
        else:
            require(len(self.segments) <= MAX_SEGMENTS, "segments",
                    f"lists {len(self.segments)} segments, more than {MAX_SEGMENTS}")
            total_m = sum(s.length_m for s in self.segments)
            require(total_m <= MAX_TERRAIN_M, "segments",
                    f"add up to {show(total_m)} m, more than {show(MAX_TERRAIN_M)} m")
        _within(self.roughness_m, 0.0, MAX_ROUGHNESS_M, "roughness_m", " m")

    @property
    def length_m(self) -> float:
        """The profile's length: the segments', or the rolling profile's requested length."""
        return self.rolling_length_m if self.rolling else sum(s.length_m for s in self.segments)


@dataclass
class SpeedSection:
    """Desired speed: ramps from 0 to ``target_mps`` over ``ramp_s`` (feedforward uses the slope)."""

    target_mps: float = 4.2
    ramp_s: float = 3.0

    def validate(self) -> None:
        require(0 < self.target_mps <= MAX_SPEED_MPS, "target_mps",
                f"must be in (0, {show(MAX_SPEED_MPS)}] m/s, got {show(self.target_mps)}")
        # the upper bound is the run's step cap (Scenario.validate)
        require(self.ramp_s > 0, "ramp_s", f"must be > 0, got {show(self.ramp_s)}")


@dataclass
class RoverSection:
    """The rover plant: physics timestep (s), payload the controller does not know (kg), the
    robot (a shipped robot's name, or an MJCF ``.xml``, a ``.urdf`` or ``.xacro``: made
    absolute when loaded, see the module's rule for paths; the default ``models/rover.xml``
    is the shipped rover), and for a URDF the wheels' radius (m; 0 = from their collision
    geometry), joints (empty = detected) and motor torque limit (N m; 0 = their ``<limit
    effort>``), and the folders searched for its ``package://`` names (paths as the robot's;
    then ROS_PACKAGE_PATH);
    whether its Gazebo ``mu1``/``mu2`` set its contacts' friction, its xacro arguments
    (name -> value) and what a collision mesh not found does ("strict": bad input;
    "primitive": replaced by a cylinder or box)."""

    timestep_s: float = 0.002
    payload_kg: float = 0.0
    robot: str = "models/rover.xml"
    wheel_radius_m: float = 0.0
    wheels: list[str] = field(default_factory=list)
    wheel_effort_nm: float = 0.0
    package_paths: list[str] = field(default_factory=list)
    max_duration_s: float = 0.0
    gazebo_friction: bool = True
    xacro_args: dict = field(default_factory=dict)
    missing_meshes: Literal["strict", "primitive"] = "strict"

    def validate(self) -> None:
        _within(self.timestep_s, *TIMESTEP_RANGE_S, "timestep_s", " s")
        require(isinstance(self.xacro_args, dict), "xacro_args",
                f"must be a table of strings (xacro's name:=value), got {show(self.xacro_args)}")
        for name, value in self.xacro_args.items():
            require(isinstance(value, str), f"xacro_args.{name}",
                    f"must be a string (xacro's arguments are text: --set "
                    f"'rover.xacro_args.{name}=\"{show(value)}\"'), got {show(value)}")
        _within(self.payload_kg, 0.0, MAX_PAYLOAD_KG, "payload_kg", " kg")
        # the upper bound is the run's step cap (Scenario.validate)
        require(self.max_duration_s >= 0, "max_duration_s", "must be >= 0 (0 = from the profile)")
        require(self.wheel_radius_m >= 0, "wheel_radius_m", "must be >= 0 (0 = from the URDF)")
        require(self.wheel_effort_nm >= 0, "wheel_effort_nm", "must be >= 0 (0 = from the URDF)")
        # the radius's range, and whether each wheel names a wheel joint, and only once, are
        # the robot's to check (rcsmflc.plants.robot), where a library user's values are checked too


@dataclass
class NoiseSection:
    """Measurement noise: Gaussian std of the measured speed (m/s), seeded."""

    velocity_std: float = 0.0

    def validate(self) -> None:
        _within(self.velocity_std, 0.0, MAX_NOISE_MPS, "velocity_std", " m/s")


@dataclass
class HybridSection:
    """Gains of the hybrid structure, eqs. (52)-(55): Kp (1/s) and Kd (dimensionless), and the
    low-pass time constants (s) on the error rate (Kd) and on the speed the PD term sees."""

    kp: float = 10.0
    kd: float = 0.0
    derivative_filter_s: float = 0.05
    speed_filter_s: float = 0.02

    def validate(self) -> None:
        require(0 < self.kp <= MAX_KP_PER_S, "kp",
                f"must be in (0, {show(MAX_KP_PER_S)}] 1/s, got {show(self.kp)}")
        _within(self.kd, 0.0, MAX_KD, "kd")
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
class RecordingSection:
    """How a run's recording is written (:mod:`rcsmflc.views.recording`): ``rate_hz`` bounds
    the rows per simulated second of every series and of the 3-D poses (0 = every sample;
    None = the recording's default, ``rcsmflc.views.recording.DEFAULT_RATE_HZ``)."""

    rate_hz: float | None = None

    def validate(self) -> None:
        require(self.rate_hz is None or (math.isfinite(self.rate_hz) and self.rate_hz >= 0),
                "rate_hz", f"must be >= 0 (0 = every sample), got {show(self.rate_hz)}")


@dataclass
class Scenario:
    """A validated scenario."""

    name: str = ""
    description: str = ""
    plant: Literal["welding", "rover", "lti"] = "welding"
    seed: int = 0
    welding: WeldingSection = field(default_factory=WeldingSection)
    lti: LTISection = field(default_factory=LTISection)
    phases: list[Phase] = field(default_factory=list)
    terrain: TerrainSection = field(default_factory=lambda: TerrainSection(rolling=True))
    speed: SpeedSection = field(default_factory=SpeedSection)
    rover: RoverSection = field(default_factory=RoverSection)
    noise: NoiseSection = field(default_factory=NoiseSection)
    hybrid: HybridSection = field(default_factory=HybridSection)
    heading: dict = field(default_factory=dict)
    controller: dict = field(default_factory=dict)
    metrics: MetricsSection = field(default_factory=MetricsSection)
    recording: RecordingSection = field(default_factory=RecordingSection)

    def validate(self) -> None:
        require(0 <= self.seed <= MAX_SEED, "seed", f"must be in [0, {MAX_SEED}], got {show(self.seed)}")
        if self.plant == "lti":
            # a scenario without [lti] has the default section, which build() did not check
            try:
                self.lti.validate()
            except ConfigError as exc:
                raise ConfigError(f"lti.{exc}") from None
        if self.plant in DISCRETE_PLANTS:
            require(len(self.phases) > 0, "phases", "must list at least one phase")
            sec = self.plant_section
            for i, ph in enumerate(self.phases):
                _within(ph.end, -sec.Y_MAX, sec.Y_MAX, f"phases[{i}].end", sec.Y_UNIT)
                if ph.kind == "sine":
                    _within(ph.offset, -sec.Y_MAX, sec.Y_MAX, f"phases[{i}].offset", sec.Y_UNIT)
                    top = sec.Y_MAX - abs(ph.offset)
                    _within(abs(ph.amplitude), 0.0, top, f"phases[{i}].amplitude",
                            f"{sec.Y_UNIT} (|amplitude| + |offset| <= {show(sec.Y_MAX)})")
                if ph.start is not None:
                    _within(ph.start, -sec.Y_MAX, sec.Y_MAX, f"phases[{i}].start", sec.Y_UNIT)
        self._check_steps()

    @property
    def plant_section(self) -> WeldingSection:
        """The section of a discrete plant: ``[lti]`` or ``[welding]``."""
        return self.lti if self.plant == "lti" else self.welding

    def _check_steps(self) -> None:
        """At most :data:`MAX_STEPS` simulated steps, so no accepted input runs for hours
        or fills the memory (checked in floats: 1e300 / 1e-6 is inf, not an overflow)."""
        if self.plant in DISCRETE_PLANTS:
            dt = self.plant_section.sample_period_s
            for i, ph in enumerate(self.phases):
                require(ph.duration_s / dt <= MAX_STEPS, f"phases[{i}].duration_s",
                        f"= {show(ph.duration_s)} s is {show(ph.duration_s / dt)} samples of "
                        f"{self.plant}.sample_period_s = {show(dt)} s, more than "
                        f"{show(MAX_STEPS)} per run")
            self.check_samples()
        else:
            dt = self.rover.timestep_s
            limit_s = self.rover_time_limit_s(self.terrain.length_m)
            if self.rover.max_duration_s:
                field, what = "rover.max_duration_s", f"= {show(limit_s)} s"
            else:
                field, what = "rover", (f"run's time limit, {show(limit_s)} s (speed.ramp_s + 2 x "
                                        f"terrain length / speed.target_mps + 10 s),")
            require(limit_s / dt <= MAX_STEPS, field,
                    f"{what} is {show(limit_s / dt)} steps of rover.timestep_s = {show(dt)} s, "
                    f"more than {show(MAX_STEPS)} per run")

    def check_samples(self, trials: int = 1, law: str = "") -> None:
        """At most :data:`MAX_STEPS` samples in all phases of a discrete plant, ``trials``
        times over (iterative learning repeats the run; ``law`` names whose trials)."""
        steps = sum(self.phase_samples()) * trials
        per_trial = f" x controller.{law}.trials = {trials}" if trials > 1 else ""
        require(steps <= MAX_STEPS, "phases",
                f"make {show(float(steps))} samples in all (duration_s / {self.plant}."
                f"sample_period_s{per_trial}), more than {show(MAX_STEPS)} per run")

    def phase_samples(self) -> list[int]:
        """Samples of each phase of a discrete plant (at least one)."""
        dt = self.plant_section.sample_period_s
        return [max(1, round(ph.duration_s / dt)) for ph in self.phases]

    def rover_time_limit_s(self, length_m: float) -> float:
        """Simulated time after which a rover run stops if the rover has not yet driven
        ``length_m``: ``rover.max_duration_s``, or (0) twice the time at the target speed
        plus the ramp and 10 s."""
        sp = self.speed
        return self.rover.max_duration_s or (sp.ramp_s + 2.0 * length_m / sp.target_mps + 10.0)

    @property
    def controller_name(self) -> str:
        return self.controller.get("name", "rcsmflc")


# -- loading ------------------------------------------------------------------------------------
def builtin() -> dict[str, Path]:
    """Built-in scenario names and their files."""
    return {p.stem: p for p in sorted(SCENARIO_DIR.glob("*.toml"))}


def load_raw(ref: str, _including: tuple[Path, ...] = ()) -> tuple[dict, Path]:
    """The TOML mapping of a built-in name or a path to a ``.toml`` file.

    A ``base`` that is not a built-in name is a path relative to the file that names it;
    ``_including`` is the chain of files that led here (to name a cycle of bases).
    """
    known = builtin()
    field = "base" if _including else "scenario"  # a file's base, or the command line's name
    path = known.get(ref)
    if path is None:
        if not ref.strip():
            examples = " or ".join(n for n in ("rover-uphill", "welding-step") if n in known)
            raise ConfigError(f"scenario: the name is empty (give a built-in name, one of the "
                              f"{len(known)} `rcsmflc list` shows, e.g. {examples}; or a path "
                              f"to a .toml file)")
        path = Path(ref)
        if _including and not path.is_absolute():
            path = _including[-1].parent / path
        if not (path.suffix == ".toml" or path.exists()):
            raise ConfigError(f"{field}: unknown scenario "
                              f"{ref!r} (built-in: {', '.join(known)})")
    try:
        resolved = path.resolve()
    except (OSError, RuntimeError, ValueError) as exc:  # a symlink loop, a NUL in the path
        raise ConfigError(f"{field}: cannot read "
                          f"{show(str(path))}: {exc}") from None
    if resolved in _including:
        chain = " -> ".join(p.name for p in (*_including[_including.index(resolved):], resolved))
        raise ConfigError(f"base: the scenarios extend each other in a cycle: {chain}")
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        where = ""
        if not Path(ref).is_absolute():  # name the folder a relative path was taken from
            folder = _including[-1].parent if _including else Path.cwd()
            where = f" (taken from {folder}: {_relative_to(_including)})"
        raise ConfigError(f"{field}: cannot read {path}: {exc.strerror}{where}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"scenario: {path} is not UTF-8 text (byte {exc.start}); save it as "
                          f"UTF-8") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"scenario: {path} is not valid TOML: {exc}") from None
    data.setdefault("name", path.stem)
    resolve_paths(data, path.resolve().parent, f"in {path}")
    base = data.pop("base", None)
    if base is not None:
        # ``base = "other"``: start from another scenario's data, this file's tables win.
        if not isinstance(base, str) or not base.strip():
            raise ConfigError(f"base: expected another scenario's name or file, got {show(base)}")
        parent, _ = load_raw(base, (*_including, resolved))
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


def toml_literal(v: Any) -> str:
    """A value as the TOML literal ``--set`` parses back to the same value (the inverse of
    :func:`parse_value`)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_literal(x) for x in v) + "]"
    raise TypeError(v)


def apply_override(data: dict, assignment: str) -> None:
    """Apply ``KEY=VALUE`` with a dotted key to the raw mapping (list items by index).

    A path (:data:`PATH_FIELDS`) is relative to the working directory: ``--set`` is the
    command line."""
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
    value = resolve_field(".".join(parts), parse_value(text), Path.cwd(), "on the command line")
    if isinstance(node, list):
        if not last.isdigit() or int(last) >= len(node):
            raise ConfigError(f"--set: {key}: no such list item")
        node[int(last)] = value
    else:
        node[last] = value


# -- paths ----------------------------------------------------------------------------------------
#: the fields that are paths: (dotted key, whether it is a list of them, whether the file must
#: exist).  ``rover.robot`` may be a shipped robot's name instead; ``package_paths`` are
#: folders searched, so a missing one is only not searched.
PATH_FIELDS = (("rover.robot", False, True), ("rover.package_paths", True, False),
               ("controller.rulebase.file", False, True), ("heading.rulebase.file", False, True))
#: what a robot file ends in
ROBOT_SUFFIXES = (".urdf", ".xacro", ".xml")


def _relative_to(including: tuple[Path, ...] | str) -> str:
    """Why a relative path was taken from its folder, for an error message."""
    if isinstance(including, str):
        where = including
    else:
        where = f"in {including[-1]}" if including else "on the command line"
    if where.startswith("on the command line"):
        return "a path on the command line is relative to the working directory"
    return f"a path {where} is relative to that file's folder"


def resolve_paths(data: dict, folder: Path, origin: str) -> None:
    """Make the path fields (:data:`PATH_FIELDS`) of a raw mapping absolute, in place:
    relative ones are taken from ``folder``; ``origin`` (``"in FILE"``, ``"on the command
    line"``) says where they were written, for the message naming a missing one."""
    for key, _, _ in PATH_FIELDS:
        *tables, last = key.split(".")
        node = data
        for t in tables:
            node = node.get(t) if isinstance(node, dict) else None
        if isinstance(node, dict) and last in node:
            node[last] = resolve_field(key, node[last], folder, origin)


def resolve_field(key: str, value: Any, folder: Path, origin: str) -> Any:
    """The value of dotted ``key`` with its paths made absolute if it is a path field
    (:data:`PATH_FIELDS`; any other key's value is returned as it is)."""
    for name, many, must_exist in PATH_FIELDS:
        if name == key:
            if not many:
                return resolve_path(value, folder, origin, key, must_exist)
            if isinstance(value, list):
                return [resolve_path(v, folder, origin, f"{key}[{i}]", must_exist)
                        for i, v in enumerate(value)]
    return value


def resolve_path(value: Any, folder: Path, origin: str, field: str,
                 must_exist: bool = True) -> Any:
    """One path field's value made absolute (a value that is not a string is left for the
    field's own check to refuse).  ``rover.robot`` may be a shipped robot's name."""
    if not isinstance(value, str) or not value.strip():
        return value
    if field == "rover.robot" and value in ROBOTS:
        return str(shipped_robot(value))
    path = Path(value).expanduser()
    if path.is_absolute():  # a missing one is the field's own check to name
        return str(path)
    full = folder / path
    if must_exist and not full.exists():
        hint = ""
        if field == "rover.robot":
            hint = "; or a shipped robot's name, as `rcsmflc robots` lists them"
            if "/" not in value and path.suffix not in ROBOT_SUFFIXES:
                raise ConfigError(f"{field}: {value!r} is not a shipped robot's name, nor a "
                                  f"file in {folder} ({_relative_to(origin)}){hint}")
        raise ConfigError(f"{field}: no such file {value!r} in {folder} ({_relative_to(origin)})"
                          f"{hint}")
    return str(full.resolve()) if full.exists() else str(full)


def robot_label(robot: str) -> str | None:
    """How file names name a scenario's robot: None for the default rover, else a shipped
    robot's name, or the file's stem (``mybot``)."""
    path = Path(robot) if Path(robot).is_absolute() else MODELS_DIR.parent / robot
    if path == DEFAULT_ROBOT_XML:
        return None
    for name, (file, _) in ROBOTS.items():
        if path == MODELS_DIR / file:
            return name
    return path.stem


def load(ref: str, overrides: list[str] | tuple[str, ...] = (), controller: str | None = None,
         seed: int | None = None, robot: str | None = None) -> Scenario:
    """Load, override and validate a scenario; raises :class:`ConfigError` on bad input.

    ``robot`` (the CLI's ``--robot``: a shipped robot's name, or a path relative to the
    working directory) replaces ``rover.robot`` and is for rover scenarios only.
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
        try:
            path = resolve_path(str(robot), Path.cwd(), "on the command line", "rover.robot")
        except ConfigError as exc:
            raise ConfigError(f"--robot{str(exc).removeprefix('rover.robot')}") from None
        data.setdefault("rover", {})["robot"] = path
    _reject_nonfinite(data, "")
    _reject_other_plant(data)
    return build(Scenario, data)


def _reject_other_plant(data: dict) -> None:
    """A section of another plant would be ignored: refuse it, naming section and plant."""
    plant = data.get("plant", "welding")
    if not isinstance(plant, str) or plant not in PLANT_SECTIONS:
        return  # build() names the allowed plants
    own = PLANT_SECTIONS[plant]
    for key in data:
        owners = [p for p, sections in PLANT_SECTIONS.items() if key in sections]
        if owners and key not in own:
            raise ConfigError(f"{key}: only for the {' or '.join(owners)} plant; scenario "
                              f"{data.get('name')!r} has plant = {plant!r} (its sections: "
                              f"{', '.join(own)})")


def _reject_nonfinite(node: Any, where: str) -> None:
    if isinstance(node, float) and not math.isfinite(node):
        raise ConfigError(f"{where}: must be finite, got {show(node)}")
    if isinstance(node, dict):
        for k, v in node.items():
            _reject_nonfinite(v, f"{where}.{k}" if where else k)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            _reject_nonfinite(v, f"{where}[{i}]")
