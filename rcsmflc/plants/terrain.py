"""Procedural terrain from a grade profile, and the MuJoCo world the rover drives in.

A scenario gives the terrain as a :class:`GradeProfile`: a list of ``(length_m, grade)``
segments along the horizontal x axis (grade = dz/dx), with optional linear blends of
``transition_m`` centred on each boundary.  :func:`rolling_profile` draws a seeded random
profile of the same type.  The height is the exact integral of the blended grade, so z(x)
is C1.  Each segment may also carry a ``cross_grade`` (dz/dy, + = the left side, +y, higher),
blended over the same ``transition_m``: the height is ``z(x, y) = h(x) + c(x) y``, a side slope.
The terrain extends ``RUN_IN_M`` behind x = 0 and ``RUN_OFF_M`` beyond the last segment, both
at the neighbouring segment's grades.

Where the terrain is built: :func:`build_arena` (the ground alone) and :func:`build_world`
(ground + rover + payload + options), two kinds of ground:

``segments`` (default)
    Thin tilted boxes laid end to end whose top faces follow the profile: one box per
    constant-grade stretch (never split: a seam kicks), several short chords through each
    blend.  The grade under the robot is the profile's grade exactly; use it for the paper
    cases and any test that compares against the profile.  Where the cross grade changes the
    surface is twisted, which no box is: the chords there are at most ``MAX_CROSS_CHORD_M``
    long, each with the mean cross grade over it, so neighbouring faces meet with a step of
    at most ``|dc| MAX_CROSS_CHORD_M |y| / T`` (0.3 mm at the wheels, y = 0.3 m, for a 10 %
    change over 2 m); a constant side slope has no step.
``heightfield``
    A MuJoCo ``hfield`` sampled from the profile every ``hfield_dx_m`` (0.05 m), plus optional
    seeded roughness of standard deviation ``roughness_m``.  Use it for rough terrain and
    when a single terrain mesh is wanted; the grade is the profile's only to sampling
    accuracy, and a sphere rolling over the facets picks up a little vertical jitter.

Measured figures (``tools/measure_terrain.py``, mujoco 4.1.0, timestep 2 ms, the tyres' soft
friction of ``TYRE_IMPRATIO``): the rover under a speed P-loop + grade feed-forward at ~4.1 m/s
over 30 m flat, 40 m at +10 %, 40 m at -10 %, 20 m flat, blends of 2 m, no heading loop.
Grade = tan(chassis pitch) against the profile over the constant part of each stretch (0.5 m
clear of the blends, first 2 s skipped); jitter = chassis height above the terrain and
vertical velocity on the flat run-in.

============================  =====================  =====================  =======================
figure                        segments               heightfield            heightfield, rough 5 mm
============================  =====================  =====================  =======================
grade error, mean |.|         <= 3.3e-5              <= 2.4e-5              <= 1.3e-3
grade error, max |.|          2.3e-4                 3.3e-4                 2.7e-2
height jitter, std / p-p      1e-9 / 9e-9 m          4.1e-5 / 2.2e-4 m      2.8e-3 / 1.9e-2 m
vertical velocity std / p-p   5e-9 / 3.4e-8 m/s      6.5e-3 / 4.6e-2 m/s    0.10 / 0.84 m/s
lateral drift over 130 m      3.6e-9 m               0.24 m                 0.45 m (max 1.7 m)
max |roll|                    3e-9 deg               0.04 deg               2.2 deg
us per mj_step / plant step   7.9 / 8.2              19.3 / 19.0            19.6 / 20.1
============================  =====================  =====================  =======================

On ``segments`` the rover is symmetric to rounding.  On ``heightfield`` the facet contacts give
small yaw kicks, which the soft tyres turn into 0.24 m of drift over 130 m without a heading
loop (0.004 m with the stiff contacts of impratio 10); the heading loop
(:mod:`rcsmflc.control.heading`, on by default) holds the line.  With roughness the drift is a random
walk.  A seam between two collinear boxes kicked the chassis by 2 cm/s vertically,
hence one box per constant stretch.  The plant's own overhead is under 0.5 us per step (the
heightfield's narrow phase makes its mj_step 2.5x dearer).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from dm_control import mjcf

from ..resources import DEFAULT_ROBOT_XML

#: terrain behind x = 0, at the first segment's grade (the robot starts at x = 0.5 m)
RUN_IN_M = 5.0
#: terrain beyond the last segment, at the last segment's grade, so the robot never falls off
RUN_OFF_M = 20.0
#: half width of the ground across y (the default; ``terrain.width_m`` sets the width)
HALF_WIDTH_M = 5.0
#: size of the roughness bumps on ``heightfield`` terrain (grid spacing of the random heights)
ROUGHNESS_CELL_M = 0.25
#: longest chord through a blend on ``segments`` terrain; sag <= |dgrade| x 0.25^2 / (8 T)
MAX_CHORD_M = 0.25
#: longest chord through a blend of the cross grade (the twisted part of the surface)
MAX_CROSS_CHORD_M = 0.02
#: MuJoCo's ratio of frictional to normal contact impedance for the wheels' contacts.  Soft
#: friction lets a loaded contact creep at a speed proportional to its force, as a tyre's
#: contact patch slips: at 0.03 the default rover on a 10 % side slope at 4.2 m/s creeps
#: downhill at 0.044 m/s, a slip angle of 0.6 deg under a side force of 0.1 of the load, i.e.
#: a cornering stiffness of about 10 x load per rad (pneumatic tyres: 6-11 per rad, 0.1-0.2
#: per degree).  Longitudinally the same creep is a slip of about 2 % at full traction on a
#: 15 % grade.  Against a stiff contact (impratio 10, where the side slope was harmless: 0.15 m
#: of drift over 150 m) the paper cases' IAE under the tuned PI moves by less than 1 %.
TYRE_IMPRATIO = 0.03
#: half thickness of the ground boxes
BOX_HALF_THICKNESS_M = 0.1
#: where the rover starts, and the gap between its wheels and the ground at the start
START_X_M = 0.5
START_CLEARANCE_M = 0.005

KINDS = ("segments", "heightfield")


@dataclass
class GradeProfile:
    """Grade z'(x) as constant-grade segments with linear blends between them.

    Parameters
    ----------
    segments : list of (length_m, grade) or (length_m, grade, cross_grade)
        ``length_m`` is the horizontal x extent (> 0), ``grade`` = dz/dx as a fraction
        (0.10 = 10 %), ``cross_grade`` = dz/dy (default 0; + = the left side higher).  The
        first segment starts at x = 0; a flat run-in, if wanted, is the scenario's first
        segment.
    transition_m : float
        Length over which the grade blends linearly from one segment's grade to the next,
        centred on the boundary; 0 = sharp corners.  It must fit: at most the length of every
        interior segment and twice that of the first and last.

    The validated values are cached at construction: build a new profile rather than
    editing one.
    """

    segments: list[tuple[float, float]]
    transition_m: float = 0.0
    #: the scenario field a generated profile comes from (None: the segments are the
    #: scenario's own ``terrain.segments``), so that a message names what the user set
    generated_by: str | None = field(default=None, compare=False)
    _starts: np.ndarray = field(init=False, repr=False, compare=False)
    _grades: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.segments) == 0:
            raise ValueError("terrain.segments must list at least one (length_m, grade) pair")
        lengths, grades, crosses = [], [], []
        for i, seg in enumerate(self.segments):
            try:
                values = [float(v) for v in seg]
                if len(values) not in (2, 3):
                    raise ValueError
            except (TypeError, ValueError):
                raise ValueError(
                    f"terrain.segments[{i}] = {seg!r} must be (length_m, grade) or (length_m, "
                    f"grade, cross_grade), numbers"
                ) from None
            length_m, grade, cross = (*values, 0.0)[:3]
            if not (math.isfinite(length_m) and length_m > 0.0):
                raise ValueError(f"terrain.segments[{i}].length_m = {length_m:g} must be > 0")
            if not math.isfinite(grade):
                raise ValueError(f"terrain.segments[{i}].grade = {grade:g} must be finite")
            if not math.isfinite(cross):
                raise ValueError(f"terrain.segments[{i}].cross_grade = {cross:g} must be finite")
            lengths.append(length_m)
            grades.append(grade)
            crosses.append(cross)
        t = float(self.transition_m)
        if not (math.isfinite(t) and t >= 0.0):
            raise ValueError(f"terrain.transition_m = {t:g} must be >= 0")
        n = len(lengths)
        for i, length_m in enumerate(lengths):
            # each boundary's blend takes t/2 from both neighbours; blends must not overlap
            blends = (i > 0) + (i < n - 1)
            if 0.5 * t * blends > length_m + 1e-12:
                raise ValueError(
                    f"terrain.transition_m = {t:g} does not fit terrain.segments[{i}].length_m "
                    f"= {length_m:g} (the blends at its ends would overlap)"
                )
        self.segments = list(zip(lengths, grades))
        self.transition_m = t
        self._starts = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
        self._grades = np.asarray(grades)
        self._crosses = np.asarray(crosses)
        self._crosses_list = crosses
        self._length = float(np.sum(lengths))
        # grade steps at the interior boundaries; the height is g0 x + sum dg_j R(x - b_j)
        self._b = self._starts[1:].copy()
        self._dg = np.diff(self._grades)
        # plain-Python copies for the scalar fast path (one call per physics step)
        self._starts_list = self._starts.tolist()
        self._grades_list = self._grades.tolist()

    # -- geometry -------------------------------------------------------------------------

    @property
    def boundaries_m(self) -> np.ndarray:
        """x of each segment's start (the first is 0), m."""
        return self._starts.copy()

    @property
    def blend_starts_m(self) -> np.ndarray:
        """x where each segment's grade starts to blend in, m: its start less half the
        transition (the blend is centred on the boundary); 0 for the first segment."""
        starts = self._starts - 0.5 * self.transition_m
        starts[0] = 0.0
        return starts

    @property
    def total_length_m(self) -> float:
        """Horizontal length of all segments, m."""
        return self._length

    @property
    def grades(self) -> np.ndarray:
        """Each segment's constant grade."""
        return self._grades.copy()

    @property
    def cross_grades(self) -> np.ndarray:
        """Each segment's constant cross grade dz/dy."""
        return self._crosses.copy()

    @property
    def has_cross_slope(self) -> bool:
        """Whether any segment has a cross grade (else the terrain is constant across y)."""
        return bool(np.any(self._crosses != 0.0))

    def segment_at(self, x_m):
        """Index of the segment containing ``x_m`` (0 before the start, last beyond the end).

        Accepts a scalar (returns int) or an array (returns an int array).
        """
        if isinstance(x_m, (float, int)):
            i = bisect_right(self._starts_list, x_m) - 1
            return min(max(i, 0), len(self._starts_list) - 1)
        i = np.searchsorted(self._starts, np.asarray(x_m, dtype=float), side="right") - 1
        return np.clip(i, 0, len(self._starts) - 1)

    def grade_at(self, x_m):
        """Grade dz/dx at ``x_m`` (scalar -> float, array -> array), blends included."""
        if isinstance(x_m, (float, int)):
            return self._blend_scalar(float(x_m), self._grades_list)
        return self._blend(x_m, self._grades)

    def cross_grade_at(self, x_m):
        """Cross grade dz/dy at ``x_m`` (scalar -> float, array -> array), blended as the
        grade is."""
        if isinstance(x_m, (float, int)):
            return self._blend_scalar(float(x_m), self._crosses_list)
        return self._blend(x_m, self._crosses)

    def _blend(self, x_m, values: np.ndarray):
        x = np.asarray(x_m, dtype=float)
        g = np.full(x.shape, values[0])
        t = self.transition_m
        for b, dg in zip(self._b, np.diff(values)):
            if t > 0.0:
                g += dg * np.clip((x - b) / t + 0.5, 0.0, 1.0)
            else:
                g += dg * (x >= b)
        return float(g) if g.ndim == 0 else g

    def surface_at(self, x_m, y_m=0.0):
        """Height z(x, y) = h(x) + c(x) y of the ground, m."""
        return self.height_at(x_m) + self.cross_grade_at(x_m) * np.asarray(y_m, dtype=float)

    def height_at(self, x_m):
        """Height z(x) along y = 0 with z(0) = 0: the exact integral of :meth:`grade_at`."""
        scalar = np.ndim(x_m) == 0
        x = np.asarray(x_m, dtype=float)
        z = self._grades[0] * x
        t = self.transition_m
        for b, dg in zip(self._b, self._dg):
            u = x - b
            if t > 0.0:
                # integral of the unit ramp from -t/2 to t/2: 0, then (u + t/2)^2 / 2t, then u
                r = np.where(u <= -0.5 * t, 0.0,
                             np.where(u >= 0.5 * t, u, (u + 0.5 * t) ** 2 / (2.0 * t)))
            else:
                r = np.maximum(u, 0.0)
            z = z + dg * r
        return float(z) if scalar else z

    def _blend_scalar(self, x: float, g: list[float]) -> float:
        # bisect + at most one blend: a few hundred ns, cheap enough for every physics step
        s = self._starts_list
        i = min(max(bisect_right(s, x) - 1, 0), len(s) - 1)
        h = 0.5 * self.transition_m
        if h > 0.0:
            if i > 0 and x - s[i] < h:
                return g[i - 1] + (g[i] - g[i - 1]) * ((x - s[i]) / (2.0 * h) + 0.5)
            if i + 1 < len(s) and s[i + 1] - x < h:
                return g[i] + (g[i + 1] - g[i]) * ((x - s[i + 1]) / (2.0 * h) + 0.5)
        return g[i]

    def constant_stretches_m(self, margin_m: float = 0.0) -> list[tuple[float, float]]:
        """(x_start, x_end) of each segment's constant-grade part, shrunk by ``margin_m``."""
        h = 0.5 * self.transition_m
        out = []
        n = len(self._starts_list)
        for i, (x0, (length_m, _)) in enumerate(zip(self._starts_list, self.segments)):
            lo = x0 + (h if i > 0 else 0.0) + margin_m
            hi = x0 + length_m - (h if i < n - 1 else 0.0) - margin_m
            out.append((lo, hi))
        return out


def rolling_profile(
    seed: int,
    length_m: float,
    max_grade: float,
    *,
    max_cross_grade: float = 0.0,
    run_in_m: float = 10.0,
    min_segment_m: float = 15.0,
    max_segment_m: float = 40.0,
) -> GradeProfile:
    """A seeded random rolling terrain: random grades in ±``max_grade``, blended smoothly.

    A flat run-in of ``run_in_m`` is followed by segments of random length in
    [``min_segment_m``, ``max_segment_m``] with grades uniform in ±``max_grade``, blended
    over ``min_segment_m`` so the grade is continuous and piecewise linear (rolling hills,
    never a corner).  Every blended grade lies between two segment grades, so
    |grade| <= ``max_grade`` everywhere.  With ``max_cross_grade`` each segment (the run-in
    too) also draws a cross grade uniform in ±``max_cross_grade``, after its grade, so the
    grades of a seed do not depend on it.

    Returns
    -------
    GradeProfile
        Its segments are the metric phases of a rolling scenario.
    """
    # named as a scenario sets them (terrain.rolling_*), the one way a user reaches them
    if not (math.isfinite(length_m) and length_m > 0.0):
        raise ValueError(f"terrain.rolling_length_m = {length_m:g} must be > 0")
    if not (math.isfinite(max_grade) and max_grade >= 0.0):
        raise ValueError(f"terrain.rolling_max_grade = {max_grade:g} must be >= 0")
    if not (math.isfinite(max_cross_grade) and max_cross_grade >= 0.0):
        raise ValueError(f"terrain.rolling_max_cross_grade = {max_cross_grade:g} must be >= 0")
    if not (0.0 < min_segment_m <= max_segment_m):
        raise ValueError(
            f"terrain.min_segment_m = {min_segment_m} must be > 0 and <= terrain.max_segment_m"
        )
    if run_in_m < 0.5 * min_segment_m:
        raise ValueError(
            f"terrain.run_in_m = {run_in_m} must be >= min_segment_m / 2 = {0.5 * min_segment_m}"
        )
    rng = np.random.default_rng(seed)
    # the cross grades from a stream of their own: a seed's grades stay what they were
    cross_rng = np.random.default_rng([seed, 1])

    def cross() -> float:
        return float(cross_rng.uniform(-max_cross_grade, max_cross_grade)) if max_cross_grade \
            else 0.0

    segments = [(float(run_in_m), 0.0, cross())]
    x = run_in_m
    while x < length_m:
        seg = float(rng.uniform(min_segment_m, max_segment_m))
        grade = float(rng.uniform(-max_grade, max_grade))
        if length_m - (x + seg) < 0.5 * min_segment_m:
            seg = max(length_m - x, 0.5 * min_segment_m)  # no sliver at the end
        segments.append((seg, grade, cross()))
        x += seg
    return GradeProfile(segments=segments, transition_m=float(min_segment_m),
                        generated_by="terrain.rolling_max_grade")


# -- MJCF ---------------------------------------------------------------------------------


def _terrain_span_m(profile: GradeProfile) -> tuple[float, float]:
    return -RUN_IN_M, profile.total_length_m + RUN_OFF_M


def _surface_knots_m(profile: GradeProfile) -> np.ndarray:
    """x of the corners of the piecewise-linear surface laid by ``segments`` terrain."""
    x_lo, x_hi = _terrain_span_m(profile)
    t = profile.transition_m
    knots = [x_lo, x_hi]
    dc = np.diff(profile.cross_grades)
    for b, twist in zip(profile.boundaries_m[1:], dc):
        if t > 0.0:
            chord_m = MAX_CROSS_CHORD_M if twist else MAX_CHORD_M
            n = max(4, math.ceil(t / chord_m))
            knots.extend(np.linspace(b - 0.5 * t, b + 0.5 * t, n + 1).tolist())
        else:
            knots.append(float(b))
    # one box per constant stretch, however long: a seam between two collinear boxes gives
    # a sphere rolling over it a measurable kick (~2 cm/s vertical at 4 m/s)
    return np.unique(np.asarray(knots))


def _add_ground_style(arena: mjcf.RootElement) -> mjcf.Element:
    arena.asset.add("texture", name="skybox", type="skybox", builtin="gradient",
                    rgb1=[0.4, 0.6, 0.8], rgb2=[0.0, 0.0, 0.0], width=256, height=256)
    grid = arena.asset.add("texture", name="grid", type="2d", builtin="checker",
                           rgb1=[0.35, 0.4, 0.3], rgb2=[0.45, 0.5, 0.4], width=256, height=256)
    arena.worldbody.add("light", name="sun", pos=[0, 0, 50], dir=[0.3, 0.2, -1],
                        directional=True, castshadow=False)
    return arena.asset.add("material", name="ground", texture=grid, texrepeat=[1, 1],
                           texuniform=True)


def build_arena(
    profile: GradeProfile,
    kind: str = "segments",
    seed: int = 0,
    *,
    roughness_m: float = 0.0,
    width_m: float = 2.0 * HALF_WIDTH_M,
    hfield_dx_m: float = 0.05,
    friction: float = 1.0,
) -> mjcf.RootElement:
    """The ground alone: tilted boxes (``segments``) or a heightfield (``heightfield``).

    Parameters
    ----------
    profile : GradeProfile
    kind : {"segments", "heightfield"}
    seed : int
        Seeds the heightfield roughness.
    roughness_m : float
        Standard deviation of seeded random bumps (about ``ROUGHNESS_CELL_M`` across) added
        to the heightfield; ``heightfield`` only.
    width_m : float
        The ground's width across y, centred on y = 0.
    hfield_dx_m : float
        Heightfield sample spacing along x.
    friction : float
        Sliding friction of the ground geoms.

    Returns
    -------
    dm_control.mjcf.RootElement
        With a light and a skybox; the timestep is the caller's (see :func:`build_world`).
    """
    if kind not in KINDS:
        raise ValueError(f"terrain.kind = {kind!r} is unknown; allowed: {', '.join(KINDS)}")
    if not (math.isfinite(roughness_m) and roughness_m >= 0.0):
        raise ValueError(f"terrain.roughness_m = {roughness_m} must be >= 0")
    if roughness_m > 0.0 and kind != "heightfield":
        raise ValueError("terrain.roughness_m needs terrain.kind = 'heightfield'")
    if not (math.isfinite(width_m) and width_m > 0.0):
        raise ValueError(f"terrain.width_m = {width_m} must be > 0")
    half_width_m = 0.5 * width_m
    arena = mjcf.RootElement(model="arena")
    arena.compiler.angle = "radian"
    material = _add_ground_style(arena)
    fr = [friction, 0.005, 0.0001]

    if kind == "segments":
        x = _surface_knots_m(profile)
        z = profile.height_at(x)
        c = profile.cross_grade_at(x)
        h = BOX_HALF_THICKNESS_M
        for i, (x0, x1, z0, z1) in enumerate(zip(x[:-1], x[1:], z[:-1], z[1:])):
            # the plane z = z0 + g (x - x0) + c y through the chord, c the chord's mean cross
            # grade (exact on a constant stretch)
            g = (z1 - z0) / (x1 - x0)
            frame = plane_frame(g, 0.5 * (c[i] + c[i + 1]))
            x_axis, normal = frame[:, 0], frame[:, 2]
            mid = np.array([0.5 * (x0 + x1), 0.0, 0.5 * (z0 + z1)])
            # the box's ends run along y in the plane, so neighbours meet along one line
            half_len = 0.5 * float(np.array([x1 - x0, 0.0, z1 - z0]) @ x_axis)
            quat = np.empty(4)
            mujoco.mju_mat2Quat(quat, frame.ravel())
            # top face centred on the chord's midpoint: move down along the box normal
            arena.worldbody.add(
                "geom", name=f"ground_{i}", type="box", size=[half_len, half_width_m, h],
                pos=(mid - h * normal).tolist(), quat=quat.tolist(),
                material=material, friction=fr,
            )
        return arena

    # heightfield: columns along x, rows along y, MuJoCo scales values in [0, 1] by size[2]
    x_lo, x_hi = _terrain_span_m(profile)
    ncol = math.ceil((x_hi - x_lo) / hfield_dx_m) + 1
    xs = np.linspace(x_lo, x_hi, ncol)
    # a profile constant across y needs two rows; roughness needs lateral resolution too
    nrow = 2 if roughness_m == 0.0 else math.ceil(width_m / ROUGHNESS_CELL_M) + 1
    # MJCF's elevation lists the rows from +y down to -y (as an image's rows run), measured:
    # a parked robot's roll is atan(cross_grade) on both kinds (tests/test_cross_slope.py)
    ys = np.linspace(half_width_m, -half_width_m, nrow)
    z = profile.height_at(xs)[None, :] + profile.cross_grade_at(xs)[None, :] * ys[:, None]
    if roughness_m > 0.0:
        # independent bumps on a square grid of ROUGHNESS_CELL_M, linear between grid points
        # along x: bumps about that size in both directions, no single-sample spikes
        rng = np.random.default_rng(seed)
        x_coarse = np.arange(x_lo, x_hi + ROUGHNESS_CELL_M, ROUGHNESS_CELL_M)
        coarse = rng.standard_normal((nrow, x_coarse.size))
        bumps = np.stack([np.interp(xs, x_coarse, row) for row in coarse])
        z = z + bumps * (roughness_m / max(bumps.std(), 1e-12))
    z_min, z_max = float(z.min()), float(z.max())
    z_range = max(z_max - z_min, 1e-3)
    arena.asset.add(
        "hfield", name="terrain", nrow=nrow, ncol=ncol,
        size=[0.5 * (x_hi - x_lo), half_width_m, z_range, 0.5],
        elevation=((z - z_min) / z_range).ravel().tolist(),
    )
    arena.worldbody.add("geom", name="ground", type="hfield", hfield="terrain",
                        pos=[0.5 * (x_lo + x_hi), 0.0, z_min], material=material, friction=fr)
    return arena


def build_world(
    profile: GradeProfile,
    kind: str = "segments",
    seed: int = 0,
    timestep_s: float = 0.002,
    payload_kg: float = 0.0,
    robot: str | Path | mjcf.RootElement = DEFAULT_ROBOT_XML,
    *,
    roughness_m: float = 0.0,
    friction: float = 1.0,
    width_m: float = 2.0 * HALF_WIDTH_M,
) -> mjcf.RootElement:
    """Arena + rover (free joint) resting at x = ``START_X_M``, pitched to the local grade.

    Parameters
    ----------
    profile, kind, seed, roughness_m, width_m
        See :func:`build_arena`.
    timestep_s : float
        Physics step.
    payload_kg : float
        Extra mass rigidly fixed at the chassis centre (unknown to the controller);
        0 adds no body.
    robot : path or dm_control.mjcf.RootElement
        The rover MJCF, as a file or an element (used up: the world adopts it): no free
        joint, its first body the chassis (see :mod:`rcsmflc.plants.robot` for the rest).
    friction : float
        Sliding friction of ground and wheels (MuJoCo takes the larger of the two, so both
        are set); a wheel geom with a ``priority`` (a URDF's Gazebo friction) keeps its own.

    Returns
    -------
    dm_control.mjcf.RootElement
        The robot's names carry the prefix ``rover/`` (e.g. ``rover/forward_vel``).
    """
    if not (math.isfinite(payload_kg) and payload_kg >= 0.0):
        raise ValueError(f"payload_kg = {payload_kg} must be >= 0")
    if not (math.isfinite(timestep_s) and timestep_s > 0.0):
        raise ValueError(f"timestep_s = {timestep_s} must be > 0")
    if not (math.isfinite(friction) and friction > 0.0):
        raise ValueError(f"friction = {friction} must be > 0")
    arena = build_arena(profile, kind, seed, roughness_m=roughness_m, friction=friction,
                        width_m=width_m)
    arena.option.timestep = timestep_s
    # elliptic cone + high impratio: the soft contact's creep under traction stays tiny
    arena.option.cone = "elliptic"
    arena.option.impratio = TYRE_IMPRATIO

    if not isinstance(robot, mjcf.RootElement):
        robot = mjcf.from_path(str(robot))
    robot.model = "rover"
    chassis = robot.worldbody.body[0]
    if payload_kg > 0.0:
        payload = chassis.add("body", name="payload")
        payload.add("geom", name="payload", type="box", size=[0.1, 0.1, 0.03], mass=payload_kg,
                    contype=0, conaffinity=0, group=2, rgba=[0.2, 0.4, 0.9, 1])
    wheels = _wheel_contact_geoms(robot)
    for geom in wheels:
        if geom.priority is None:  # a geom outranking the ground keeps its own friction
            geom.friction = [friction, 0.005, 0.0001]

    # the robot sits on the local plane, heading along +x, its lowest point (the wheels'
    # bottom, for the rover r below the chassis origin) clear of it
    rot = plane_frame(profile.grade_at(START_X_M), profile.cross_grade_at(START_X_M),
                      forward=True)
    depth_m = depth_below_chassis_m(robot)
    z0 = profile.height_at(START_X_M) + (depth_m + START_CLEARANCE_M) / rot[2, 2]
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, rot.ravel())
    frame = arena.attach(robot)
    frame.pos = [START_X_M, 0.0, z0]
    frame.quat = quat.tolist()
    frame.add("freejoint", name="root")
    return arena


def plane_frame(grade: float, cross_grade: float, *, forward: bool = False) -> np.ndarray:
    """Rotation (columns: x, y, z axes) of a frame on the plane ``z = grade x + cross_grade y``,
    z its normal.

    ``forward``: x runs along the plane's line above the x axis (a robot heading +x: no yaw);
    else y runs along the line above the y axis (a ground box whose ends neighbours share).
    With both grades non-zero the two differ by a yaw of about ``grade * cross_grade``.
    """
    normal = np.array([-grade, -cross_grade, 1.0])
    normal /= np.linalg.norm(normal)
    if forward:
        x_axis = np.array([1.0, 0.0, grade]) / math.hypot(1.0, grade)
        return np.column_stack([x_axis, np.cross(normal, x_axis), normal])
    y_axis = np.array([0.0, 1.0, cross_grade]) / math.hypot(1.0, cross_grade)
    return np.column_stack([np.cross(y_axis, normal), y_axis, normal])


def depth_below_chassis_m(robot: mjcf.RootElement) -> float:
    """How far the robot's lowest ground-touching point lies below the chassis origin, m.

    Measured along the chassis -z axis on the robot compiled alone (chassis fixed, joints at
    zero): exact for spheres, the geom's bounding box for other shapes (a little high for a
    tilted cylinder, never low).  Only geoms that collide with the ground count.
    """
    model = mujoco.MjModel.from_xml_string(robot.to_xml_string(), robot.get_assets())
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    chassis = 1  # the robot's first body (the world is 0)
    rot_c = data.xmat[chassis].reshape(3, 3)
    depth = -math.inf
    for g in range(model.ngeom):
        # the ground has contype = conaffinity = 1
        if not (model.geom_contype[g] & 1 or model.geom_conaffinity[g] & 1):
            continue
        rot = rot_c.T @ data.geom_xmat[g].reshape(3, 3)           # geom axes, chassis frame
        z = float(rot_c[:, 2] @ (data.geom_xpos[g] - data.xpos[chassis]))
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE:
            low = z - float(model.geom_size[g, 0])
        else:
            center, half = model.geom_aabb[g, :3], model.geom_aabb[g, 3:]
            low = z + float(rot[2] @ center) - float(np.abs(rot[2]) @ half)
        depth = max(depth, -low)
    if depth == -math.inf:
        raise ValueError("robot: no geom touches the ground (every contype/conaffinity is 0)")
    return depth


def _wheel_contact_geoms(robot: mjcf.RootElement) -> list:
    """The geoms of class ``wheel_contact``: the spheres the wheels touch the ground with."""
    geoms = [g for g in robot.find_all("geom")
             if g.dclass is not None and g.dclass.dclass == "wheel_contact"]
    if not geoms:
        raise ValueError("robot: no geom of class 'wheel_contact' (the wheel spheres)")
    return geoms
