"""Several objects in one mesh file: find the separate bodies and pick the one to plan on.

A *body* is a group of connected pieces of surface whose bounding boxes overlap or come within
:data:`TOUCH_TOLERANCE` (10 %) of the mesh's bounding-box diagonal of each other: a handle
modelled as its own shell pushed into a mug, a scan's inner wall, or a scan's part that floats a
little off the rest (YCB's spray bottle head, 1.6 cm above its body, 5 % of the diagonal; the
skillet lid's knob, 2 %) stays with its object, while two mugs a mug's width apart, or a mug
beside a hammer, are two bodies. Groups with less than :data:`MIN_BODY_SHARE` of the surface
area are *fragments* (scan specks), not bodies.

The pipeline plans on the whole mesh when it holds one body (its fragments kept, as before),
and on the largest body by surface area when it holds several (ties: the first in the file);
:class:`BodyChoice` records which, and says so in a note.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import trimesh

__all__ = ["BodyChoice", "choose_body", "split_bodies", "MIN_BODY_SHARE", "TOUCH_TOLERANCE",
           "MAX_PIECES", "BODY_RULE"]

MIN_BODY_SHARE = 0.01  # a group with less of the surface area is a fragment, not a body
TOUCH_TOLERANCE = 0.1  # boxes this close on every axis (share of the mesh's diagonal) touch
MAX_PIECES = 2000  # more connected pieces than this (a triangle soup): taken as one body
BODY_RULE = "largest by surface area"


@dataclass(frozen=True)
class BodyChoice:
    """Which body of the mesh was planned on.

    Attributes
    ----------
    count : int
        Separate bodies in the mesh (>= 1; fragments not counted).
    faces : (m,) int
        The planned-on faces, indices into the loaded mesh (all of them when ``count`` is 1).
    area_share : float
        Share of the mesh's surface area that the planned-on faces hold.
    fragments : int
        Fragments (groups under :data:`MIN_BODY_SHARE` of the area) left out; 0 when ``count``
        is 1, since then the whole mesh is used.
    rule : str
        How the body was chosen.
    """

    count: int
    faces: np.ndarray
    area_share: float
    fragments: int = 0
    rule: str = BODY_RULE

    @property
    def note(self) -> str | None:
        """A sentence for the plan's notes, or None when the mesh holds one body."""
        if self.count <= 1:
            return None
        extra = f" and {self.fragments} small fragment(s)" if self.fragments else ""
        return (f"the mesh holds {self.count} separate bodies; planned on the {self.rule} "
                f"({len(self.faces)} faces, {self.area_share:.0%} of the area) and ignored the "
                f"other {self.count - 1}{extra}; to grasp another, pass a mesh of it alone")

    def to_dict(self) -> dict[str, Any]:
        return {"count": int(self.count), "rule": self.rule, "n_faces": int(len(self.faces)),
                "area_share": float(self.area_share), "ignored_bodies": int(self.count - 1),
                "ignored_fragments": int(self.fragments)}


def split_bodies(mesh: trimesh.Trimesh) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The mesh's bodies and fragments.

    Parameters
    ----------
    mesh : trimesh.Trimesh

    Returns
    -------
    bodies : list of (m_i,) int
        Face indices of each body, largest surface area first (ties: the first in the file).
    fragments : list of (m_j,) int
        Face indices of each fragment.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n_faces = len(mesh.faces)
    adjacency = np.asarray(mesh.face_adjacency, dtype=np.int64).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(adjacency)), (adjacency[:, 0], adjacency[:, 1])),
                       shape=(n_faces, n_faces))
    n_pieces, piece = connected_components(graph, directed=False)
    everything = [np.arange(n_faces)]
    if n_pieces == 1 or n_pieces > MAX_PIECES:
        return everything, []
    tri = np.asarray(mesh.triangles, dtype=float)
    lo = np.full((n_pieces, 3), np.inf)
    hi = np.full((n_pieces, 3), -np.inf)
    np.minimum.at(lo, piece, tri.min(axis=1))
    np.maximum.at(hi, piece, tri.max(axis=1))
    tol = TOUCH_TOLERANCE * float(np.linalg.norm(hi.max(axis=0) - lo.min(axis=0)))
    touch = ((lo[:, None, :] <= hi[None, :, :] + tol)
             & (lo[None, :, :] <= hi[:, None, :] + tol)).all(axis=2)
    n_groups, group_of_piece = connected_components(coo_matrix(touch), directed=False)
    if n_groups == 1:
        return everything, []
    group = group_of_piece[piece]
    area = np.bincount(group, weights=np.asarray(mesh.area_faces, dtype=float),
                       minlength=n_groups)
    first = np.full(n_groups, n_faces)
    np.minimum.at(first, group, np.arange(n_faces))
    order = np.lexsort((first, -area))  # largest first, then first in the file
    share = area / area.sum()
    bodies = [np.flatnonzero(group == g) for g in order if share[g] >= MIN_BODY_SHARE]
    fragments = [np.flatnonzero(group == g) for g in order if share[g] < MIN_BODY_SHARE]
    return bodies, fragments


def choose_body(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh, BodyChoice]:
    """The mesh to plan on and which body it is (see the module docstring).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        A loaded mesh (:func:`handlegrasp.load_mesh`).

    Returns
    -------
    body : trimesh.Trimesh
        ``mesh`` itself when it holds one body; else a new mesh of the largest body's faces (in
        their order), whose ``metadata["face_index"]`` maps its faces to the input's.
    choice : BodyChoice
    """
    bodies, fragments = split_bodies(mesh)
    if len(bodies) <= 1:
        return mesh, BodyChoice(count=1, faces=np.arange(len(mesh.faces)), area_share=1.0)
    faces = bodies[0]
    area = np.asarray(mesh.area_faces, dtype=float)
    body = trimesh.Trimesh(np.array(mesh.vertices), np.array(mesh.faces)[faces], process=False)
    body.remove_unreferenced_vertices()
    index = np.asarray(mesh.metadata.get("face_index", np.arange(len(mesh.faces))))
    body.metadata.update({k: v for k, v in mesh.metadata.items() if k != "face_index"})
    body.metadata["face_index"] = index[faces]
    choice = BodyChoice(count=len(bodies), faces=faces,
                        area_share=float(area[faces].sum() / area.sum()),
                        fragments=len(fragments))
    return body, choice
