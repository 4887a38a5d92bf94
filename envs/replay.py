"""Replays of trials: a rerun recording over sim time, a PNG snapshot, and opening a replay.

rerun is imported only when a recording is made; MuJoCo's renderer only when a snapshot is taken
(off-screen with ``MUJOCO_GL=osmesa`` on a CPU machine, set before ``mujoco`` is imported).

Entities of a trial recording (timeline ``sim_time``)::

    world/object              Transform3D of the object body   (per frame)
    world/object/hull_i       Mesh3D of each convex hull        (static, object frame)
    world/object/planned      the planned contacts and normals  (static, object frame)
    world/hand                Transform3D of the hand base      (per frame)
    world/target              the hand's mocap target           (per frame)
    world/fingertips          Points3D, one per fingertip       (per frame)
    world/contacts            Points3D of fingertip contacts    (per frame)
    world/forces              Arrows3D of the contact forces    (per frame)
    plots/finger_force        Scalars, N per finger             (per frame)
    phase                     TextLog at each phase change
    outcome                   TextDocument with the TrialResult (static)
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from handlegrasp.errors import InputError, MissingExtraError

if TYPE_CHECKING:
    from envs.config import TrialConfig
    from envs.env import GraspEnv
    from envs.scene import Scene

__all__ = ["TrialRecorder", "ReplayLaunch", "open_replay", "snapshot", "has_display"]

log = logging.getLogger(__name__)
FORCE_ARROW_SCALE = 0.005  # m of arrow per newton


def _rerun() -> Any:
    try:
        import rerun as rr
    except ImportError as exc:  # pragma: no cover - rerun-sdk is a core dependency
        raise MissingExtraError("trial replays need rerun-sdk: pip install rerun-sdk") from exc
    return rr


def _xyzw(wxyz: np.ndarray) -> list[float]:
    return [float(wxyz[1]), float(wxyz[2]), float(wxyz[3]), float(wxyz[0])]


class TrialRecorder:
    """Writes one trial to an ``.rrd`` file (see the module docstring for the entities)."""

    def __init__(self, path: str | PathLike[str], scene: Scene, config: TrialConfig) -> None:
        rr = _rerun()
        self.rr = rr
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.scene = scene
        self.config = config
        self.rec = rr.RecordingStream("handlegrasp_trial", recording_id=self.path.stem)
        self.rec.save(str(self.path))
        self._phase = ""
        rec = self.rec
        rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        for i, (v, f) in enumerate(zip(scene.hull_vertices, scene.hull_faces, strict=True)):
            faces = np.asarray(f, dtype=np.uint32)
            if len(faces) == 0:
                from scipy.spatial import ConvexHull

                faces = ConvexHull(v).simplices.astype(np.uint32)
            rec.log(
                f"world/object/hull_{i}",
                rr.Mesh3D(vertex_positions=v.astype(np.float32), triangle_indices=faces,
                          albedo_factor=_hull_colour(i)),
                static=True,
            )
        rec.log(
            "world/object/planned",
            rr.Arrows3D(origins=scene.contacts, vectors=scene.normals * scene.hand.radius * 2,
                        colors=[[255, 220, 0]]),
            static=True,
        )

    def log(self, env: GraspEnv) -> None:
        """Log the state of ``env`` at its current time."""
        rr, rec, scene, data = self.rr, self.rec, self.scene, env.data
        rec.set_time("sim_time", duration=float(env.time))
        phase = self.config.phases.name_at(env.time)
        if phase != self._phase:
            rec.log("phase", rr.TextLog(f"phase: {phase}"))
            self._phase = phase
        b, h = scene.object_body, scene.hand_body
        for entity, i in (("world/object", b), ("world/hand", h)):
            pose = rr.Transform3D(translation=data.xpos[i], quaternion=_xyzw(data.xquat[i]))
            rec.log(entity, pose)
        rec.log(
            "world/target",
            rr.Points3D(data.mocap_pos[scene.mocap][None], radii=scene.hand.radius * 0.3,
                        colors=[[60, 200, 60]]),
        )
        rec.log(
            "world/fingertips",
            rr.Points3D(data.geom_xpos[scene.tip_geoms], radii=scene.hand.radii,
                        colors=[[230, 130, 30]], labels=[str(i) for i in range(scene.n_fingers)]),
        )
        points, forces, tips = env.contact_points()
        red = [[220, 30, 30]]
        rec.log("world/contacts", rr.Points3D(points, radii=scene.hand.radius * 0.25, colors=red))
        rec.log(
            "world/forces",
            rr.Arrows3D(origins=points, vectors=forces * FORCE_ARROW_SCALE, colors=[[220, 30, 30]]),
        )
        per_finger = np.zeros(scene.n_fingers)
        np.add.at(per_finger, tips, np.linalg.norm(forces, axis=1))
        rec.log("plots/finger_force", rr.Scalars(per_finger))

    def finish(self, result: Any) -> None:
        """Log the outcome and close the file."""
        rr = self.rr
        text = json.dumps(result.to_dict(), indent=2, default=str)
        self.rec.log("outcome", rr.TextDocument(text, media_type="text/markdown"), static=True)
        level = "INFO" if result.success else "WARN"
        self.rec.log("phase", rr.TextLog(f"outcome: {result.reason}", level=level))
        self.rec.flush()
        self.rec.disconnect()


def _hull_colour(i: int) -> list[int]:
    rng = np.random.default_rng(i)
    return [int(x) for x in rng.integers(90, 230, size=3)] + [255]


# --- opening a replay -------------------------------------------------------------------------
@dataclass(frozen=True)
class ReplayLaunch:
    """What :func:`open_replay` did: the viewer command, the files, and whether it was started."""

    command: str
    files: tuple[Path, ...]
    spawned: bool

    def __str__(self) -> str:
        return self.message

    @property
    def message(self) -> str:
        """One line for the user: what was opened, or the command to run where a display is."""
        if self.spawned:
            return f"opened {len(self.files)} recording(s) in the rerun viewer: {self.command}"
        return f"no display here; to view, run: {self.command}"


def has_display() -> bool:
    """True where a GUI viewer can open (an X11/Wayland display, or macOS/Windows)."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def rerun_executable() -> list[str]:
    """The command that starts the rerun viewer (the venv's ``rerun``, else ``python -m rerun``)."""
    here = Path(sys.executable).with_name("rerun")
    if here.is_file():
        return [str(here)]
    found = shutil.which("rerun")
    return [found] if found else [sys.executable, "-m", "rerun"]


def open_replay(path: str | PathLike[str], *, spawn: bool | None = None) -> ReplayLaunch:
    """Open an ``.rrd`` file, or every ``.rrd`` under a results folder, in the rerun viewer.

    Parameters
    ----------
    path
        A ``.rrd`` file or a folder holding some (searched recursively).
    spawn
        Start the viewer (detached). ``None``: only when :func:`has_display`.

    Returns
    -------
    ReplayLaunch
        ``.message`` is the line to show the user.

    Raises
    ------
    InputError
        The path does not exist, or holds no ``.rrd`` file.
    """
    p = Path(path)
    if p.is_dir():
        files = tuple(sorted(p.rglob("*.rrd")))
        if not files:
            raise InputError(f"no .rrd recording under {p}; give an .rrd file or a results folder")
    elif p.is_file():
        if p.suffix != ".rrd":
            raise InputError(f"{p} is not a rerun recording; expected a .rrd file or a folder")
        files = (p,)
    else:
        raise InputError(f"{p} does not exist; expected a .rrd file or a results folder")
    argv = [*rerun_executable(), *map(str, files)]
    command = " ".join(_quote(a) for a in argv)
    spawn = has_display() if spawn is None else spawn
    if spawn:
        subprocess.Popen(  # noqa: S603 - our own executable and files
            argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
        )
    return ReplayLaunch(command=command, files=files, spawned=bool(spawn))


def _quote(s: str) -> str:
    import shlex

    return shlex.quote(s)


# --- PNG snapshot ------------------------------------------------------------------------------
def snapshot(
    env: GraspEnv, path: str | PathLike[str], *, width: int = 480, height: int = 360
) -> Path | None:
    """Render the current state of ``env`` to a PNG with MuJoCo's off-screen renderer.

    Returns the path, or ``None`` (with a logged message) where no OpenGL context can be made:
    set ``MUJOCO_GL=osmesa`` (Debian: ``apt-get install libosmesa6``) or ``egl`` before
    importing mujoco.
    """
    import mujoco

    try:
        renderer = mujoco.Renderer(env.model, height=height, width=width)
    except Exception as exc:  # noqa: BLE001 - any GL failure means: no snapshot here
        log.warning("no PNG snapshot: no OpenGL context (%s); set MUJOCO_GL=osmesa", exc)
        return None
    try:
        cam = mujoco.MjvCamera()
        cam.lookat[:] = env.data.xipos[env.scene.object_body]
        cam.distance = 4.0 * env.scene.extent
        cam.azimuth, cam.elevation = 135.0, -25.0
        renderer.update_scene(env.data, camera=cam)
        pixels = renderer.render()
    finally:
        renderer.close()
    from PIL import Image

    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(pixels).save(out)
    return out
