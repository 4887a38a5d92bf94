"""A PNG snapshot gallery of a few trials: each trial replayed in MuJoCo to the end of its lift
(the executed contacts, the same seed and harness) and rendered off-screen, then tiled with its
outcome as the caption. Needs an OpenGL context (``MUJOCO_GL=osmesa`` on a CPU machine); where
there is none the gallery is skipped with a message (and the report says so), the rest of the
report is unaffected. A trial simulated on the single-hull decomposition fallback says so in its
caption."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .trial import caught_warnings

__all__ = ["pick_trials", "snapshot_trial", "write_gallery", "GALLERY_FILE"]

GALLERY_FILE = "gallery.png"
log = logging.getLogger(__name__)


def pick_trials(records: Sequence[dict[str, Any]], count: int) -> list[dict[str, Any]]:
    """Up to ``count`` simulated trials, spread over planners, a success and a failure of each
    where there are both, in the records' order."""
    ran = [r for r in records if r.get("status") == "ok" and r.get("executed_contacts")]
    planners = list(dict.fromkeys(r["planner"] for r in ran))
    picks: list[dict[str, Any]] = []
    for want in (True, False):
        for p in planners:
            hit = next((r for r in ran if r["planner"] == p and bool(r["success"]) == want
                        and r not in picks), None)
            if hit is not None and len(picks) < count:
                picks.append(hit)
    # then the rest, trials that reached the lift first (a dropped object shows little)
    rest = sorted((r for r in ran if r not in picks), key=lambda r: not r.get("lifted"))
    return picks + rest[:max(0, count - len(picks))]


def snapshot_trial(task: Any, record: dict[str, Any], path: Path) -> Path | None:
    """Replay ``record``'s executed grasp to the end of the lift and render it to ``path``."""
    import envs
    from envs.trial import ScriptedPolicy

    config = task.trial_config if task.trial_config is not None else envs.TrialConfig()
    contacts = np.asarray(record["executed_contacts"], dtype=float)
    normals = np.asarray(record.get("executed_normals") or record["normals"], dtype=float)
    env = envs.GraspEnv(task.obj.mesh(), contacts, normals, mu=task.mu, config=config)
    ts = env.reset()
    policy = ScriptedPolicy.from_env(env, task.seed)
    dt = config.steps_per_control * config.timestep
    stop = config.phases.lift[1]
    while not ts.last() and env.time < stop and not env.unstable:
        ts = env.step(policy(env.time + dt, env))
    return envs.snapshot(env, path)


def write_gallery(out: Path, records: Sequence[dict[str, Any]], tasks: Sequence[Any],
                  count: int) -> str | None:
    """Render ``count`` trials to ``OUT/snapshots/*.png`` and tile them into ``OUT/gallery.png``.

    Returns the gallery's file name, or None when nothing could be rendered.
    """
    by_key = {t.key: t for t in tasks}
    shots: list[tuple[Path, dict[str, Any]]] = []
    for record in pick_trials(records, count):
        task = by_key.get(record["key"])
        if task is None:
            continue
        name = record["key"].replace("/", "_").replace("|", "__") + ".png"
        try:
            with caught_warnings([]):  # a fallback was already reported with its trial
                path = snapshot_trial(task, record, out / "snapshots" / name)
        except Exception as exc:  # a snapshot is an illustration: never fail the report
            log.warning("no snapshot of %s: %s: %s", record["key"], type(exc).__name__, exc)
            continue
        if path is None:  # no OpenGL here
            return None
        shots.append((path, record))
    if not shots:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from PIL import Image

    cols = min(3, len(shots))
    rows = -(-len(shots) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 3.9 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (path, r) in zip(axes.ravel(), shots, strict=False):
        ax.imshow(np.asarray(Image.open(path)))
        verdict = ("held" if r["success"] else r.get("reason")) + (
            " [ONE hull: CoACD failed]" if r.get("fallback") else "")
        ax.set_title(f"{r['corpus']}/{r['object']}\n{r['planner']} #{r['trial']}: {verdict}",
                     fontsize=9, color="green" if r["success"] else "firebrick")
    fig.suptitle("Trials at the end of the lift", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.96), h_pad=2.0)
    fig.savefig(out / GALLERY_FILE, dpi=100)
    plt.close(fig)
    return GALLERY_FILE
