"""The rule surface of an extracted rule base in a Rerun recording (``rcsmflc extract``).

Logged once (static, no timeline) beside the run it was formed from:

* ``rules/surface`` (Mesh3D): U over E x Edot at the rule centres, two triangles per cell,
  coloured from blue (lowest U) to red (highest); the axes are scaled to the unit cube
  (e, edot and U each from its lowest to its highest centre / consequent), because their
  units differ by orders of magnitude;
* ``rules/centres`` (Points3D): one point per rule, grey where it was filled from its
  neighbours (little support), labelled with its U;
* ``rules/axes`` (Arrows3D): the three axes, labelled with their quantity and range;
* ``rules/table`` (TextDocument): partitions, the consequent table and the supports.

:class:`RuleSurface` is an attachment of :class:`rcsmflc.runs.runner.RunResult`: the recording
calls its :meth:`~RuleSurface.log` with the run's and shows :meth:`~RuleSurface.view` as the
first tab of the documents.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from ..control.rulebase import RuleBase
from .recording import plant_units

#: colours of the lowest and highest U (RGB)
LOW_RGB = np.array([49, 54, 149])
HIGH_RGB = np.array([215, 48, 39])
FILLED_RGB = [150, 150, 150]


def _unit(x: np.ndarray) -> np.ndarray:
    """``x`` scaled to [0, 1] (0.5 throughout if it does not vary)."""
    lo, hi = float(np.min(x)), float(np.max(x))
    return np.full_like(x, 0.5) if hi <= lo else (x - lo) / (hi - lo)


def surface_mesh(rb: RuleBase) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vertices (unit cube: e, edot, U), triangles and RGB colours of the rule surface;
    vertex ``i * n_edot + j`` is the rule ``(E_i, Edot_j)``."""
    ce, cd = np.asarray(rb.e_centres), np.asarray(rb.edot_centres)
    u = np.asarray(rb.table, dtype=float)
    n_e, n_d = u.shape
    ge, gd = np.meshgrid(_unit(ce), _unit(cd), indexing="ij")
    z = _unit(u)
    verts = np.stack([ge.ravel(), gd.ravel(), z.ravel()], axis=1)
    idx = np.arange(n_e * n_d).reshape(n_e, n_d)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    c, d = idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    tris = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    colors = (LOW_RGB + np.outer(z.ravel(), HIGH_RGB - LOW_RGB)).astype(np.uint8)
    return verts, tris.astype(np.uint32), colors


def table_markdown(rb: RuleBase, e_unit: str = "", u_unit: str = "") -> str:
    """The rule base as Markdown: provenance, the consequent table (filled rules in
    italics with a *), the supports."""
    prov = ", ".join(f"{k} {v}" for k, v in rb.provenance.items())
    head = "| E \\ Edot | " + " | ".join(f"{c:.4g}" for c in rb.edot_centres) + " |"
    sep = "|---" * (len(rb.edot_centres) + 1) + "|"
    lines = [f"# Rule base: IF e = E AND edot = Edot THEN u = U ({u_unit})", "", prov, "",
             f"{rb.filled_count} of {len(rb.e_centres) * len(rb.edot_centres)} rules filled "
             f"from their neighbours (support < {rb.min_support:.4g}), marked *.", "",
             f"## U ({u_unit}); e in {e_unit}, edot in ({e_unit})/s", "", head, sep]
    for i, ce in enumerate(rb.e_centres):
        cells = [f"*{v:.4g}*\\*" if rb.filled and rb.filled[i][j] else f"{v:.4g}"
                 for j, v in enumerate(rb.table[i])]
        lines.append(f"| {ce:.4g} | " + " | ".join(cells) + " |")
    if rb.support:
        lines += ["", "## support (sample-equivalents)", "", head, sep]
        lines += [f"| {ce:.4g} | " + " | ".join(f"{v:.3g}" for v in rb.support[i]) + " |"
                  for i, ce in enumerate(rb.e_centres)]
    return "\n".join(lines) + "\n"


def log_rule_surface(rec: rr.RecordingStream, rb: RuleBase, e_unit: str, u_unit: str) -> None:
    """The mesh, the rule centres and the axes under ``rules/`` (static)."""
    verts, tris, colors = surface_mesh(rb)
    rec.log("rules/surface", rr.Mesh3D(vertex_positions=verts, triangle_indices=tris,
                                       vertex_colors=colors), static=True)
    flat = [f for row in rb.filled for f in row] if rb.filled else [False] * len(verts)
    pcol = [FILLED_RGB if f else c.tolist() for f, c in zip(flat, colors)]
    labels = [f"{v:.3g}" + (" (filled)" if f else "")
              for v, f in zip(np.ravel(rb.table), flat)]
    rec.log("rules/centres", rr.Points3D(verts, colors=pcol, radii=0.012, labels=labels,
                                         show_labels=False), static=True)
    u = np.ravel(rb.table)
    names = [f"e: {rb.e_centres[0]:.4g} .. {rb.e_centres[-1]:.4g} {e_unit}",
             f"edot: {rb.edot_centres[0]:.4g} .. {rb.edot_centres[-1]:.4g} ({e_unit})/s",
             f"U: {u.min():.4g} .. {u.max():.4g} {u_unit}"]
    rec.log("rules/axes", rr.Arrows3D(vectors=np.eye(3) * 1.1, colors=[[200, 200, 200]] * 3,
                                      labels=names, show_labels=True), static=True)


def log_rule_table(rec: rr.RecordingStream, rb: RuleBase, e_unit: str, u_unit: str) -> None:
    """The rule base as a Markdown document at ``rules/table`` (static)."""
    rec.log("rules/table", rr.TextDocument(table_markdown(rb, e_unit, u_unit),
                                           media_type=rr.MediaType.MARKDOWN), static=True)


@dataclass
class RuleSurface:
    """A run's attachment: the rule base formed from it, logged with the run's recording."""

    rules: RuleBase

    def log(self, rec: rr.RecordingStream, plant: str) -> None:
        """Log the surface and the table, in ``plant``'s units."""
        e_unit, u_unit = plant_units(plant)
        log_rule_surface(rec, self.rules, e_unit, u_unit)
        log_rule_table(rec, self.rules, e_unit, u_unit)

    def view(self) -> rrb.Container:
        """The surface above the table, one tab."""
        return rrb.Vertical(
            rrb.Spatial3DView(origin="rules", name="rule surface U over E x Edot",
                              contents=["$origin/surface", "$origin/centres", "$origin/axes"]),
            rrb.TextDocumentView(origin="rules/table", name="rule table"),
            row_shares=[2, 1], name="rule base")
