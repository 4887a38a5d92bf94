"""A finer decomposition where the hulls, not the mesh, block a fingertip's start.

CoACD's hulls can fill a gap of the object (a handle's loop): a fingertip whose start lies in
the gap is blocked by the hulls though the mesh leaves it room. :func:`refine_scene` halves the
decomposition threshold (down to ``TrialConfig.refine_min_threshold``, at most
``TrialConfig.refine_steps`` times) while that is so, and rebuilds the scene on each finer
decomposition.
"""

from __future__ import annotations

from typing import Any

from envs.config import TrialConfig
from envs.decompose import decompose
from envs.reach import reachable
from envs.scene import Scene, build_scene
from handlegrasp.decomposition import DecompositionError
from handlegrasp.grasp import Grasp

__all__ = ["refine_scene"]


def refine_scene(obj: Any, grasp: Grasp, mu: float, scene: Scene, config: TrialConfig) -> Scene:
    """``scene``, or one on a finer decomposition when a fingertip is blocked by the hulls only.

    A finer decomposition is only taken when CoACD really made it: it is asked for without
    the single-hull fallback, and when it fails the scene keeps the coarser CoACD hulls
    (the failure is recorded in ``scene.meta["refine_errors"]``) instead of one hull that
    would fill the gap completely.
    """
    threshold = config.coacd_threshold
    for _ in range(config.refine_steps):
        # a start within start_search that the hulls block (a guess's far start counts as
        # blocked: the finer hulls may open the near one, as for any contact)
        blocked = ~scene.meta["clear"] | scene.meta["far_start"]
        if not blocked.any() or threshold <= config.refine_min_threshold:
            break
        stuck = Grasp(grasp.contacts[blocked], grasp.normals[blocked])  # near starts only
        if not reachable(obj, stuck, config=config).any():
            break  # blocked on the mesh itself: the trial reports penetration_at_start
        threshold = max(threshold / 2, config.refine_min_threshold)
        finer = config.replace(coacd_threshold=threshold, allow_fallback=False)
        try:
            dec = decompose(obj, finer)
        except DecompositionError as exc:
            scene.meta["refine_errors"] = [f"threshold {threshold:g}: {exc}"]
            break
        scene = build_scene(obj, grasp, mu=mu, config=config, decomposition=dec)
        scene.meta["coacd_threshold"] = threshold
    return scene
