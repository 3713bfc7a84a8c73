"""The 3-D scene of a rover recording: the terrain mesh, the robot's bodies and their poses,
the path travelled.

Built from the compiled MuJoCo model (its geoms, in the groups MuJoCo's viewer shows) or, for a
URDF robot, from its visual meshes (yourdfpy's trimesh scene).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import rerun as rr

from ..runs.trace import RunResult
from .rerun_columns import PALETTE, QUATERNION, TRANSLATION, Timelines, vector_column

#: mujoco geom groups shown by default in MuJoCo's own viewer; group 3 holds contact spheres
VISIBLE_GROUPS = (0, 1, 2)
#: the arena's checker colours (terrain.py's ground texture), alternating per metre of x
TERRAIN_COLORS = np.array([[89, 102, 77, 255], [115, 128, 102, 255]], dtype=np.uint8)
#: half width across y of the drawn ``segments`` ground, m (at least; the physics' is
#: ``terrain.HALF_WIDTH_M``, 5 m)
DRAWN_HALF_WIDTH_M = 15.0
TERRAIN_SIDE_COLOR = np.array([70, 60, 50, 255], dtype=np.uint8)

# MuJoCo geom type codes (mjtGeom), named here so the converter below reads as a table.
_PLANE, _HFIELD, _SPHERE, _CAPSULE, _ELLIPSOID, _CYLINDER, _BOX, _MESH = range(8)


def quat_xyzw(q_wxyz: np.ndarray) -> np.ndarray:
    """MuJoCo's (w, x, y, z) as Rerun's (x, y, z, w)."""
    q = np.asarray(q_wxyz, dtype=float)
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def _rgba_u8(rgba) -> np.ndarray:
    return np.clip(np.round(np.asarray(rgba, dtype=float) * 255.0), 0, 255).astype(np.uint8)


def _rotmat(q_wxyz) -> np.ndarray:
    w, x, y, z = (float(v) for v in q_wxyz)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


# Unit-cube faces other than the top, corners counter-clockwise seen from outside.
_BOX_FACES = np.array([
    [[-1, -1, -1], [-1, 1, -1], [1, 1, -1], [1, -1, -1]],   # -z
    [[1, -1, -1], [1, 1, -1], [1, 1, 1], [1, -1, 1]],       # +x
    [[-1, -1, -1], [-1, -1, 1], [-1, 1, 1], [-1, 1, -1]],   # -x
    [[-1, 1, -1], [-1, 1, 1], [1, 1, 1], [1, 1, -1]],       # +y
    [[-1, -1, -1], [1, -1, -1], [1, -1, 1], [-1, -1, 1]],   # -y
], dtype=float)
_BOX_NORMALS = np.array([[0, 0, -1], [1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0]], dtype=float)


def _quads(corners: np.ndarray, normals: np.ndarray, colors: np.ndarray):
    """Quads [Q, 4, 3] with one normal [Q, 3] and colour [Q, 4] each, as mesh arrays."""
    q = len(corners)
    tri = (np.array([[0, 1, 2], [0, 2, 3]])[None] + 4 * np.arange(q)[:, None, None]).reshape(-1, 3)
    return (corners.reshape(-1, 3), tri, np.repeat(normals, 4, axis=0),
            np.repeat(colors, 4, axis=0))


def _box_meshes(centers, rots, halves):
    """World-body boxes [B] as quads: top faces cut into ~1 m strips, then the other faces."""
    n_strips = np.maximum(1, np.ceil(2.0 * halves[:, 0]).astype(np.int64))
    box = np.repeat(np.arange(len(centers)), n_strips)
    first = np.repeat(np.cumsum(n_strips) - n_strips, n_strips)
    j = np.arange(len(box)) - first                    # strip index within its box
    hx, hy, hz = halves[box, 0], halves[box, 1], halves[box, 2]
    x0 = -hx + 2.0 * hx * j / n_strips[box]
    x1 = -hx + 2.0 * hx * (j + 1) / n_strips[box]
    local = np.stack([np.stack([x0, -hy, hz], -1), np.stack([x1, -hy, hz], -1),
                      np.stack([x1, hy, hz], -1), np.stack([x0, hy, hz], -1)], axis=1)
    top = np.einsum("sij,skj->ski", rots[box], local) + centers[box][:, None, :]
    parity = np.floor(0.5 * (top[:, 0, 0] + top[:, 1, 0])).astype(np.int64) % 2
    tops = _quads(top, rots[box][:, :, 2], TERRAIN_COLORS[parity])
    faces = _BOX_FACES[None] * halves[:, None, None, :]             # [B, 5, 4, 3]
    sides = np.einsum("bij,bfkj->bfki", rots, faces) + centers[:, None, None, :]
    normals = np.einsum("bij,fj->bfi", rots, _BOX_NORMALS)
    n = len(centers) * len(_BOX_FACES)
    rest = _quads(sides.reshape(n, 4, 3), normals.reshape(n, 3),
                  np.repeat(TERRAIN_SIDE_COLOR[None], n, 0))
    return [tops, rest]


def terrain_mesh(model) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The world body's geoms (the ground) as one triangle mesh.

    Boxes (``segments`` terrain) become their six faces, the top face cut into strips of
    about a metre coloured alternately (the arena's checker, so motion is visible); a
    heightfield becomes its grid; a plane a quad.  Returns positions [V, 3], triangle
    indices [T, 3] (uint32), vertex normals [V, 3] and vertex colours [V, 4] (uint8).
    """
    parts = []
    world = np.flatnonzero(model.geom_bodyid == 0)
    boxes = world[model.geom_type[world] == _BOX]
    if len(boxes):
        rots = np.stack([_rotmat(model.geom_quat[g]) for g in boxes])
        halves = model.geom_size[boxes, :3].astype(float)
        # drawn wider than the physics' ground (display only: the terrain is constant
        # across y), so that from the robot's eye it reads as ground, not as a strip
        halves[:, 1] = np.maximum(halves[:, 1], DRAWN_HALF_WIDTH_M)
        parts += _box_meshes(model.geom_pos[boxes].astype(float), rots, halves)
    for g in world:
        kind = int(model.geom_type[g])
        c = model.geom_pos[g].astype(float)
        rot = _rotmat(model.geom_quat[g])
        size = model.geom_size[g].astype(float)
        if kind == _HFIELD:
            h = int(model.geom_dataid[g])
            nrow, ncol = int(model.hfield_nrow[h]), int(model.hfield_ncol[h])
            rx, ry, zt, _ = (float(v) for v in model.hfield_size[h])
            adr = int(model.hfield_adr[h])
            elev = model.hfield_data[adr:adr + nrow * ncol].reshape(nrow, ncol) * zt
            gx, gy = np.meshgrid(np.linspace(-rx, rx, ncol), np.linspace(-ry, ry, nrow))
            pts = np.stack([gx, gy, elev], axis=-1).reshape(-1, 3) @ rot.T + c
            ij = np.arange(nrow * ncol).reshape(nrow, ncol)
            a, b = ij[:-1, :-1].ravel(), ij[:-1, 1:].ravel()
            cc, d = ij[1:, 1:].ravel(), ij[1:, :-1].ravel()
            faces = np.concatenate([np.stack([a, b, cc], 1), np.stack([a, cc, d], 1)])
            dzdx = np.gradient(elev, axis=1) / (2 * rx / max(ncol - 1, 1))
            dzdy = np.gradient(elev, axis=0) / (2 * ry / max(nrow - 1, 1))
            normals = np.stack([-dzdx, -dzdy, np.ones_like(elev)], -1).reshape(-1, 3)
            normals /= np.linalg.norm(normals, axis=1, keepdims=True)
            parts.append((pts, faces, normals @ rot.T,
                          TERRAIN_COLORS[np.floor(pts[:, 0]).astype(np.int64) % 2]))
        elif kind == _PLANE:
            hx = size[0] or 50.0  # 0 = infinite in MuJoCo: draw 50 m
            hy = size[1] or 50.0
            quad = np.array([[[-hx, -hy, 0], [hx, -hy, 0], [hx, hy, 0], [-hx, hy, 0]]])
            parts.append(_quads(quad @ rot.T + c, rot[:, 2][None], TERRAIN_COLORS[:1]))
    if not parts:
        z = np.zeros((0, 3))
        return z, np.zeros((0, 3), dtype=np.uint32), z, np.zeros((0, 4), dtype=np.uint8)
    offsets = np.cumsum([0] + [len(p[0]) for p in parts[:-1]])
    return (np.concatenate([p[0] for p in parts]),
            np.concatenate([p[1] + o for p, o in zip(parts, offsets)]).astype(np.uint32),
            np.concatenate([p[2] for p in parts]),
            np.concatenate([p[3] for p in parts]))


def log_terrain(rec: rr.RecordingStream, model, path: str = "world/terrain") -> None:
    """The ground as one static Mesh3D."""
    p, t, n, c = terrain_mesh(model)
    if len(t):
        rec.log(path, rr.Mesh3D(vertex_positions=p, triangle_indices=t, vertex_normals=n,
                                vertex_colors=c), static=True)


def robot_bodies(model) -> list[tuple[int, str]]:
    """``(body id, entity name)`` of the non-world bodies that own a visible geom."""
    out = []
    seen = set()
    for b in range(1, model.nbody):
        geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] == b
                 and model.geom_group[g] in VISIBLE_GROUPS]
        if not geoms:
            continue
        name = _short(model.body(b).name) or f"body{b}"
        if name in seen:
            name = f"{name}_{b}"
        seen.add(name)
        out.append((b, name))
    return out


def _short(name: str) -> str:
    """``rover/chassis`` -> ``chassis``: entity names without the attachment prefix."""
    return name.rstrip("/").rsplit("/", 1)[-1].replace(" ", "_")


def log_body_geoms(rec: rr.RecordingStream, model, body: int, path: str, tint=None) -> None:
    """The visible geoms of one body, static, in the body's frame (one entity per geom)."""
    for g in range(model.ngeom):
        if model.geom_bodyid[g] != body or model.geom_group[g] not in VISIBLE_GROUPS:
            continue
        kind = int(model.geom_type[g])
        size = model.geom_size[g].astype(float)
        center = model.geom_pos[g].astype(float)
        quat = quat_xyzw(model.geom_quat[g])
        color = _rgba_u8(model.geom_rgba[g])
        if tint is not None and kind == _BOX:
            color = np.array([*tint[:3], 255], dtype=np.uint8)
        name = f"{path}/{_short(model.geom(g).name) or f'geom{g}'}"
        if kind == _BOX:
            arch = rr.Boxes3D(half_sizes=[size[:3]], centers=[center], quaternions=[quat],
                              colors=[color], fill_mode="solid")
        elif kind == _CYLINDER:
            arch = rr.Cylinders3D(lengths=[2 * size[1]], radii=[size[0]], centers=[center],
                                  quaternions=[quat], colors=[color], fill_mode="solid")
        elif kind == _SPHERE:
            arch = rr.Ellipsoids3D(half_sizes=[[size[0]] * 3], centers=[center],
                                   quaternions=[quat], colors=[color], fill_mode="solid")
        elif kind == _ELLIPSOID:
            arch = rr.Ellipsoids3D(half_sizes=[size[:3]], centers=[center], quaternions=[quat],
                                   colors=[color], fill_mode="solid")
        elif kind == _CAPSULE:
            # Rerun's capsule runs from its origin along +z; MuJoCo's is centred
            start = center - _rotmat(model.geom_quat[g])[:, 2] * size[1]
            arch = rr.Capsules3D(lengths=[2 * size[1]], radii=[size[0]], translations=[start],
                                 quaternions=[quat], colors=[color], fill_mode="solid")
        elif kind == _MESH:
            m = int(model.geom_dataid[g])
            va, vn = int(model.mesh_vertadr[m]), int(model.mesh_vertnum[m])
            fa, fn = int(model.mesh_faceadr[m]), int(model.mesh_facenum[m])
            verts = model.mesh_vert[va:va + vn] @ _rotmat(model.geom_quat[g]).T + center
            arch = rr.Mesh3D(vertex_positions=verts, triangle_indices=model.mesh_face[fa:fa + fn],
                             albedo_factor=color)
        else:
            continue
        rec.log(name, arch, static=True)


def log_visual_meshes(rec: rr.RecordingStream, path: str, meshes: Sequence, tint=None) -> None:
    """A URDF link's visuals (:class:`rcsmflc.plants.robot.VisualMesh`, from yourdfpy's trimesh
    scene), static, in the link's frame: one Mesh3D entity per visual."""
    for v in meshes:
        colors = v.colors if tint is None else np.array([*tint[:3], 255], dtype=np.uint8)
        paint = {"albedo_factor": colors} if colors.ndim == 1 else {"vertex_colors": colors}
        rec.log(f"{path}/{_short(v.name)}",
                rr.Mesh3D(vertex_positions=v.vertices, triangle_indices=v.faces,
                          vertex_normals=v.normals, **paint), static=True)


def drawn_bodies(result: RunResult) -> list[tuple[int, str, Sequence | None]]:
    """``(body id, entity name, visual meshes)`` of the robot bodies the 3-D view draws, the
    chassis first: a URDF robot's links with visuals (their meshes), else the model's bodies
    with visible geoms (meshes None: the geoms are drawn)."""
    if result.visuals is not None:
        return list(result.visuals)
    return [(b, name, None) for b, name in robot_bodies(result.model)]


def log_body_poses(rec: rr.RecordingStream, path: str, index: Timelines, pos: np.ndarray,
                   quat_xyzw: np.ndarray) -> None:
    """One body's world pose at the pose samples ``index``, as one Transform3D column batch
    (what ``rr.Transform3D.columns(translation=, quaternion=)`` sends)."""
    rec.send_columns(path, indexes=index.all,
                     columns=[vector_column(TRANSLATION, pos),
                              vector_column(QUATERNION, quat_xyzw)])


#: pose samples per segment of the logged path: the trail grows in steps of this many
#: samples (4 at 62.5 Hz = 64 ms, under the chassis at 4 m/s) for a quarter of the rows
PATH_SAMPLES_PER_SEGMENT = 4


def log_path(rec: rr.RecordingStream, path: str, index: Timelines, xyz: np.ndarray,
             color) -> None:
    """The path travelled, as short strips through consecutive pose samples.

    The blueprint shows this entity over all time up to the cursor, so the path grows as
    the time cursor moves; one strip per row keeps it O(samples), not O(samples^2).
    """
    n = len(xyz)
    if n < 2:
        return
    m = PATH_SAMPLES_PER_SEGMENT
    ends = np.arange(m, n, m)
    if len(ends) == 0 or ends[-1] != n - 1:
        ends = np.append(ends, n - 1)
    # strip i runs through samples ends[i] - m .. ends[i]; the first and a short last strip
    # repeat an end point instead (a zero-length piece draws nothing) so that all strips
    # have m + 1 points and go to Rerun as one array
    take = np.clip(ends[:, None] - np.arange(m, -1, -1)[None, :], 0, None)
    take = np.maximum(take, np.concatenate([[0], ends[:-1]])[:, None])
    strips = xyz[take]
    rec.log(path, rr.LineStrips3D.from_fields(colors=color, radii=0.02), static=True)
    rec.send_columns(path, indexes=index.at(ends), columns=rr.LineStrips3D.columns(strips=strips))


def log_rover_scene(rec, result: RunResult, ctl, color_index, lane_m, shared,
                    rate_hz: float = 0.0) -> None:
    """The terrain (``shared``), the robot's bodies at their poses and the path, the poses
    at most ``rate_hz`` per simulated second (0: every pose sample)."""
    model = result.model
    tr = result.trace
    if shared:
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        log_terrain(rec, model)
    ks = tr.extra["pose_step"]
    # the poses at the recording's rate (every pose sample at rate 0)
    poses, keep = Timelines(ks * float(model.opt.timestep), ks, rate_hz).thinned()
    base = f"world/rover/{ctl}" if ctl else "world/rover"
    tint = PALETTE[color_index % len(PALETTE)] if ctl else None
    offset = np.array([0.0, lane_m, 0.0])
    if "body_pos" in tr.extra and len(ks):
        bp, bq = tr.extra["body_pos"], quat_xyzw(tr.extra["body_quat"])
        for i, (b, name, meshes) in enumerate(drawn_bodies(result)):
            if meshes is None:
                log_body_geoms(rec, model, b, f"{base}/{name}", tint)
            else:  # compared, the chassis (the first body) takes the controller's colour
                log_visual_meshes(rec, f"{base}/{name}", meshes, tint if i == 0 else None)
            log_body_poses(rec, f"{base}/{name}", poses, bp[keep, b] + offset, bq[keep, b])
    pose = tr.extra["pose"]
    path_color = PALETTE[color_index % len(PALETTE)] if ctl else [214, 39, 40]
    log_path(rec, f"world/path/{ctl}" if ctl else "world/path", poses,
             pose[keep, :3] + offset, path_color)
