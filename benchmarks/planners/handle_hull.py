"""``handle-hull``: our handle, with the exact convex-hull test instead of the sufficient one."""

from __future__ import annotations

from typing import Any, ClassVar

from .handle import HandlePlanner

__all__ = ["HandleHullPlanner"]


class HandleHullPlanner(HandlePlanner):
    """Same chain as ``handle`` but each candidate is checked by qhull: the same kind of grasps,
    found more slowly; the pair measures what the sufficient test saves."""

    name = "handle-hull"
    description = "handlegrasp.plan_grasp with the convex-hull force-closure test"
    options: ClassVar[dict[str, Any]] = {"fc_method": "hull"}
