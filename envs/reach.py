"""Can the harness's fingertips reach a planned grasp? A numpy-only check a planner can call.

The trial places each fingertip on the line of its contact normal, ``standoff`` clear of the
object, and fails with ``penetration_at_start`` where no such start exists (a contact deep in a
crease, inside a handle loop too small for any fingertip). :func:`reachable` answers the same
question on the mesh itself (no CoACD, no MuJoCo), with the same fingertip radius rule and the
same thinner-finger fallback, so a planner can drop such contacts before a trial is spent on them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from envs.config import TrialConfig
from handlegrasp.fingertip import hand_radius, start_tries
from handlegrasp.grasp import Grasp

__all__ = ["reachable", "fingertip_radius", "GAP_STEP"]

GAP_STEP = 0.001  # m between the start gaps :func:`reachable` tries (the scene's: 0.5 mm)


def fingertip_radius(extent: float, config: TrialConfig | None = None) -> float:
    """Nominal fingertip radius (m) for an object whose largest extent is ``extent`` metres:
    :func:`handlegrasp.fingertip.hand_radius` with the config's rule."""
    return hand_radius(extent, config or TrialConfig())


def reachable(
    mesh: Any, contacts: Grasp | Any, normals: Any = None, config: TrialConfig | None = None
) -> np.ndarray:
    """(n,) bool: whether each contact has a clear fingertip start on its normal line.

    Parameters
    ----------
    mesh
        The object (anything ``handlegrasp.load_mesh`` takes), in units of ``config.scale``.
    contacts, normals
        The grasp in the mesh's coordinates: a :class:`handlegrasp.Grasp` (used as it is, with
        ``normals`` None), or (n, 3) contacts and (n, 3) outward normals
        (:func:`envs.scene.as_grasp` validates them and makes the normals unit).
    config
        The trial's settings (``scale``, radius rule, ``standoff``, ``adapt_radius``).

    Notes
    -----
    A start is clear when the sphere centre lies at least radius + standoff from the surface
    (exact distance to the mesh) for some gap in [standoff, standoff + ``config.start_search``]
    (1 mm steps), as in the scene; for a contact a :class:`handlegrasp.Grasp` flags as a guess
    (``observed`` False), in [standoff, standoff + ``config.guess_search``].

    Raises
    ------
    TrialError
        A bad grasp (:func:`envs.scene.as_grasp`).
    """
    from envs.scene import as_grasp, load_object
    from handlegrasp.geometry import signed_distance

    config = config or TrialConfig()
    obj = load_object(mesh)
    grasp = as_grasp(contacts, normals)
    c, n = grasp
    s = config.scale
    c, ext = c * s, float(np.max(obj.extents)) * s
    radius = fingertip_radius(ext, config)
    tries = start_tries(radius, config)
    scaled = obj.copy()
    scaled.apply_scale(s)
    ok = np.zeros(len(c), dtype=bool)
    search = np.where(grasp.observed, config.start_search, config.guess_search)
    for reach in np.unique(search):
        rows = np.flatnonzero(search == reach)
        gaps = np.linspace(0.0, reach, round(reach / GAP_STEP) + 1)
        for r, standoff in tries:
            todo = rows[~ok[rows]]
            if not len(todo):
                break
            centres = c[todo, None, :] + (r + standoff + gaps)[None, :, None] * n[todo, None, :]
            clear = (signed_distance(scaled, centres.reshape(-1, 3)) >= r + standoff - 1e-9)
            clear = clear.reshape(len(todo), len(gaps))
            ok[todo[clear.any(axis=1)]] = True
    return ok
