"""Videos and frame strips of a humanoid run, with MuJoCo's own offscreen renderer.

MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` when it is first imported: ``egl``
(libEGL, works on a CPU through Mesa) or ``osmesa`` (the ``libosmesa6`` package).
[`use_offscreen_gl`][slipwalk.physics.humanoid.render.use_offscreen_gl] sets ``egl`` unless the user
chose one, and must run before ``mujoco`` is imported; where no backend works,
[`RenderingError`][slipwalk.physics.humanoid.render.RenderingError] says so. imageio with
imageio-ffmpeg writes the H.264 MP4.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import OutputError
from ...params import check_positive
from .model import HumanoidMissingError, mujoco_module


class RenderingError(OutputError):
    """No OpenGL backend could render offscreen (or the video could not be written)."""


def use_offscreen_gl() -> None:
    """Choose EGL for MuJoCo's offscreen rendering unless ``MUJOCO_GL`` is set."""
    os.environ.setdefault("MUJOCO_GL", "egl")


def renderer(model: Any, width: int, height: int) -> Any:
    """A ``mujoco.Renderer`` (height x width), or a
    [`RenderingError`][slipwalk.physics.humanoid.render.RenderingError] naming the fix."""
    mj = mujoco_module()
    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
    try:
        return mj.Renderer(model, height, width)
    except Exception as exc:  # the backends raise their own types (GLError, RuntimeError, ...)
        backend = os.environ.get("MUJOCO_GL", "(unset)")
        raise RenderingError(
            f"no OpenGL backend for offscreen rendering (MUJOCO_GL={backend}: "
            f"{type(exc).__name__}: {' '.join(str(exc).split())[:160]}); install libEGL "
            "(libegl1) and set MUJOCO_GL=egl, or libosmesa6 and MUJOCO_GL=osmesa"
        ) from exc


class Camera:
    """A camera that follows the robot's CoM from the side (azimuth [deg], distance [m])."""

    def __init__(self, azimuth: float = 120.0, elevation: float = -15.0, distance: float = 3.2):
        mj = mujoco_module()
        self.cam = mj.MjvCamera()
        self.cam.type = mj.mjtCamera.mjCAMERA_FREE
        self.cam.azimuth, self.cam.elevation, self.cam.distance = azimuth, elevation, distance

    def follow(self, data: Any) -> Any:
        c = data.subtree_com[0]
        self.cam.lookat[:] = (c[0], c[1], 0.75 * c[2])
        return self.cam


class VideoRecorder:
    """Frames of a run at ``fps``: pass it as ``frame=`` to
    [`.simulate.walk`][slipwalk.physics.humanoid.simulate.walk], then
    [`write`][slipwalk.physics.humanoid.render.VideoRecorder.write] the MP4 (or take `frames`)."""

    def __init__(self, fps: float = 30.0, width: int = 640, height: int = 480) -> None:
        self.fps = check_positive("video.fps", fps)
        self.width, self.height = int(width), int(height)
        self.frames: list[np.ndarray] = []
        self.times: list[float] = []
        self._renderer: Any = None
        self._mj = mujoco_module()
        self._camera: Camera | None = None
        self._next = 0.0

    def __call__(self, model: Any, data: Any, t: float) -> None:
        if t + 1e-9 < self._next:
            return
        if self._renderer is None:
            self._renderer = renderer(model, self.width, self.height)
            self._camera = Camera()
        assert self._camera is not None
        self._renderer.update_scene(data, self._camera.follow(data))
        # no shadows or reflections: on a CPU (Mesa) they cost most of a frame
        flags = self._renderer.scene.flags
        flags[self._mj.mjtRndFlag.mjRND_SHADOW] = False
        flags[self._mj.mjtRndFlag.mjRND_REFLECTION] = False
        self.frames.append(self._renderer.render().copy())
        self.times.append(t)
        self._next = t + 1.0 / self.fps

    def write(self, path: str | Path) -> Path:
        """The frames as an H.264 MP4 at ``path`` (atomic: a temporary file beside it)."""
        try:
            import imageio.v2 as imageio
        except ImportError as exc:
            raise HumanoidMissingError(
                "writing a video needs 'imageio' and 'imageio-ffmpeg': "
                "pip install 'slipwalk[humanoid]'"
            ) from exc
        path = Path(path)
        tmp = path.with_name(f".{path.stem}.partial{path.suffix}")
        try:
            with imageio.get_writer(tmp, fps=self.fps, codec="libx264", macro_block_size=8) as w:
                for f in self.frames:
                    w.append_data(f)  # type: ignore[attr-defined]
            tmp.replace(path)
        except (OSError, RuntimeError, ValueError) as exc:
            tmp.unlink(missing_ok=True)
            raise RenderingError(f"cannot write the video {path}: {exc}") from exc
        return path

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def side_by_side(a: list[np.ndarray], b: list[np.ndarray]) -> list[np.ndarray]:
    """Frames of two runs next to each other; the shorter run holds its last frame."""
    n = max(len(a), len(b))
    out = []
    for i in range(n):
        fa = a[min(i, len(a) - 1)]
        fb = b[min(i, len(b) - 1)]
        out.append(np.concatenate([fa, fb], axis=1))
    return out


__all__ = [
    "Camera",
    "RenderingError",
    "VideoRecorder",
    "renderer",
    "side_by_side",
    "use_offscreen_gl",
]
