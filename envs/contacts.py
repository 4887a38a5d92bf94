"""What the fingertips touch: the fingertip-object contacts of one MuJoCo state.

:class:`TipContacts` maps a compiled :class:`~envs.scene.Scene`'s geoms to fingers once, then
reads any ``mujoco.MjData`` of that model: which fingers touch the object, with what normal
force, where, and how deep they have sunk in. Contacts between two fingertips, or between a
fingertip and anything but the object, are not counted.
"""

from __future__ import annotations

import mujoco
import numpy as np

from envs.scene import Scene

__all__ = ["TipContacts"]


class TipContacts:
    """The fingertip-object contacts of ``scene``'s model (see the module docstring)."""

    def __init__(self, scene: Scene) -> None:
        model = scene.model
        self.n_fingers = scene.n_fingers
        self._tip_of_geom = np.full(model.ngeom, -1, dtype=np.int64)
        self._tip_of_geom[scene.tip_geoms] = np.arange(scene.n_fingers)
        self._is_object = np.zeros(model.ngeom, dtype=bool)
        self._is_object[scene.object_geoms] = True
        self._force6 = np.zeros(6)

    def active(self, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """Indices (k,) into ``data.contact`` of the fingertip-object contacts, and the finger
        (k,) of each."""
        if data.ncon == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        g = data.contact.geom[: data.ncon]
        tip = np.maximum(self._tip_of_geom[g[:, 0]], self._tip_of_geom[g[:, 1]])
        obj = self._is_object[g[:, 0]] | self._is_object[g[:, 1]]
        idx = np.flatnonzero((tip >= 0) & obj)
        return idx, tip[idx]

    def forces(self, model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
        """(n,) float: normal force (N) each fingertip applies to the object."""
        idx, tip = self.active(data)
        out = np.zeros(self.n_fingers)
        for i, k in zip(idx.tolist(), tip.tolist(), strict=True):
            mujoco.mj_contactForce(model, data, i, self._force6)
            out[k] += self._force6[0]
        return out

    def touching(self, data: mujoco.MjData) -> np.ndarray:
        """(n,) bool: which fingertips touch the object (no force computation)."""
        _, tip = self.active(data)
        out = np.zeros(self.n_fingers, dtype=bool)
        out[tip] = True
        return out

    def points(self, model: mujoco.MjModel, data: mujoco.MjData
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Contact points (k, 3), forces on the object (k, 3) and the finger (k,) of each."""
        idx, tip = self.active(data)
        points = data.contact.pos[idx].copy() if len(idx) else np.zeros((0, 3))
        forces = np.zeros((len(idx), 3))
        for row, i in enumerate(idx.tolist()):
            mujoco.mj_contactForce(model, data, i, self._force6)
            frame = data.contact.frame[i].reshape(3, 3)  # rows: normal, tangent 1, tangent 2
            f = frame.T @ self._force6[:3]  # on geom2, from geom1 along the normal
            forces[row] = f if self._is_object[data.contact.geom[i][1]] else -f
        return points, forces, tip

    def penetrations(self, data: mujoco.MjData) -> np.ndarray:
        """(n,) float: deepest penetration (m, >= 0) of each fingertip into the object."""
        idx, tip = self.active(data)
        out = np.zeros(self.n_fingers)
        if len(idx):
            np.maximum.at(out, tip, -data.contact.dist[idx])
        return np.maximum(out, 0.0)
