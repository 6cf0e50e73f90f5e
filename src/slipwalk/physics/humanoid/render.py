"""Videos and frame strips of a humanoid run, with MuJoCo's own offscreen renderer.

MuJoCo picks its OpenGL backend from ``MUJOCO_GL`` when it is first imported: ``egl``
(libEGL, works on a CPU through Mesa) or ``osmesa`` (the ``libosmesa6`` package).
[`use_offscreen_gl`][slipwalk.physics.humanoid.render.use_offscreen_gl] sets ``egl`` unless the user
chose one, and must run before ``mujoco`` is imported; where no backend works,
[`RenderingError`][slipwalk.physics.humanoid.render.RenderingError] says so. imageio with
imageio-ffmpeg writes the H.264 MP4.

Given the floor a run walks on, each frame shows its friction: the floor tinted by the
friction of the moment (icy blue at mu 0.1 and below, earth brown from 0.8 up), each
friction patch drawn on it in its own tint, and a line with the time and the friction
under the robot. The tints are visual geoms added to the rendered scene only (the model,
its contacts and the physics are untouched); the line is drawn on the image (Pillow).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import OutputError
from ...mpc.friction import Terrain
from ...params import check_positive
from ...scenario.schedule import FrictionSchedule
from .model import HumanoidMissingError, mujoco_module

ICE, EARTH = np.array([0.55, 0.80, 1.00]), np.array([0.55, 0.42, 0.30])  # rgb at mu 0.1, 0.8
TINT_ALPHA = 0.45  # the floor's own grid shows through
TINT_SIZE = 30.0  # [m] half the side of the tinted square around the robot


def friction_colour(mu: float) -> np.ndarray:
    """(4,) rgba of a floor of friction ``mu``: ICE at 0.1 and below, EARTH from 0.8 up."""
    s = float(np.clip((mu - 0.1) / 0.7, 0.0, 1.0))
    return np.array([*(ICE + s * (EARTH - ICE)), TINT_ALPHA])


class RenderingError(OutputError):
    """No OpenGL backend could render offscreen (or the video could not be written)."""


def use_offscreen_gl() -> None:
    """Choose EGL for MuJoCo's offscreen rendering unless ``MUJOCO_GL`` is set."""
    os.environ.setdefault("MUJOCO_GL", "egl")


_rendered = False  # a renderer was tried in this process (a forked child's would hang)


def rendered_here() -> bool:
    """Whether this process has tried an OpenGL renderer: a process forked after that must
    not render (EGL's state does not survive the fork; its first frame never comes)."""
    return _rendered


def renderer(model: Any, width: int, height: int) -> Any:
    """A ``mujoco.Renderer`` (height x width), or a
    [`RenderingError`][slipwalk.physics.humanoid.render.RenderingError] naming the fix."""
    mj = mujoco_module()
    model.vis.global_.offwidth = max(int(model.vis.global_.offwidth), width)
    model.vis.global_.offheight = max(int(model.vis.global_.offheight), height)
    global _rendered
    _rendered = True  # also when it fails: OpenGL may have been touched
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

    def follow(self, data: Any, fixed: tuple[float, float] | None = None) -> Any:
        """The camera on the robot's CoM, or on the floor point ``fixed`` (x, y) [m] at the
        CoM's height (a fixed camera: the robot moves, and slides, in the picture)."""
        c = data.subtree_com[0]
        x, y = (c[0], c[1]) if fixed is None else fixed
        self.cam.lookat[:] = (x, y, 0.75 * c[2])
        return self.cam


class VideoRecorder:
    """Frames of a run at ``fps``: pass it as ``frame=`` to
    [`.simulate.walk`][slipwalk.physics.humanoid.simulate.walk], then
    [`write`][slipwalk.physics.humanoid.render.VideoRecorder.write] the MP4 (or take `frames`).

    Args:
        fps: frames a second [1/s].
        width: the frame's width [px].
        height: the frame's height [px].
        floor: the floor the run walks on, ``(friction over time, patches)``
            ([`floor_of`][slipwalk.physics.replay.floor_of]): each frame shows
            its friction (tint, patches, a line of text); None: a plain floor.
        overlay: write the time and the friction under the robot on each frame.
        lookat: (x, y) [m] a fixed point the camera looks at (a frame strip in which a
            slide shows as the robot's place in the picture); None: it follows the CoM.
        distance: [m] the camera's distance from what it looks at.
    """

    def __init__(
        self,
        fps: float = 30.0,
        width: int = 640,
        height: int = 480,
        floor: tuple[FrictionSchedule, Terrain] | None = None,
        overlay: bool = True,
        lookat: tuple[float, float] | None = None,
        distance: float = 3.2,
    ) -> None:
        self.lookat = lookat
        self.distance = check_positive("video.distance", distance)
        self.fps = check_positive("video.fps", fps)
        self.width, self.height = int(width), int(height)
        self.floor = floor
        self.overlay = overlay
        self.frames: list[np.ndarray] = []
        self.times: list[float] = []
        self._renderer: Any = None
        self._mj = mujoco_module()
        self._camera: Camera | None = None
        self._next = 0.0

    def __call__(self, model: Any, data: Any, t: float) -> None:
        if t + 1e-9 < self._next:
            return
        self._capture(model, data, t)
        self._next = t + 1.0 / self.fps

    def final(self, model: Any, data: Any, t: float) -> None:
        """The walk's last instant (its end, or the fall), captured whatever the frame rate."""
        if not self.times or self.times[-1] < t - 1e-9:
            self._capture(model, data, t)

    def _capture(self, model: Any, data: Any, t: float) -> None:
        if self._renderer is None:
            self._renderer = renderer(model, self.width, self.height)
            self._camera = Camera(distance=self.distance)
        assert self._camera is not None
        self._renderer.update_scene(data, self._camera.follow(data, self.lookat))
        # no shadows or reflections: on a CPU (Mesa) they cost most of a frame
        flags = self._renderer.scene.flags
        flags[self._mj.mjtRndFlag.mjRND_SHADOW] = False
        flags[self._mj.mjtRndFlag.mjRND_REFLECTION] = False
        where = np.array(data.subtree_com[0][:2], dtype=float)
        if self.floor is not None:
            self._tint(self._renderer.scene, where, t)
        image = self._renderer.render().copy()
        if self.floor is not None and self.overlay:
            image = self._caption(image, where, t)
        self.frames.append(image)
        self.times.append(t)

    def _tint(self, scene: Any, where: np.ndarray, t: float) -> None:
        """Flat boxes on the floor, coloured by friction: the floor's of the moment around
        the robot, each patch above it (visual only: added to the scene, not the model)."""
        assert self.floor is not None
        schedule, terrain = self.floor
        lo, hi = where - TINT_SIZE, where + TINT_SIZE
        boxes = [((lo, hi), schedule.at(t), 0.001)]
        for p in terrain.patches:
            a = np.maximum(lo, (p.x[0], p.y[0]))
            b = np.minimum(hi, (p.x[1], p.y[1]))
            if np.all(a < b):
                boxes.append(((a, b), p.mu, 0.002))
        mj = self._mj
        for (a, b), mu, z in boxes:
            if scene.ngeom >= scene.maxgeom:
                break
            centre, half = (a + b) / 2, (b - a) / 2
            mj.mjv_initGeom(
                scene.geoms[scene.ngeom], mj.mjtGeom.mjGEOM_BOX,
                np.array([half[0], half[1], 0.0005]), np.array([*centre, z - 0.0005]),
                np.eye(3).ravel(), friction_colour(mu).astype(np.float32),
            )  # fmt: skip
            scene.ngeom += 1

    def _caption(self, image: np.ndarray, where: np.ndarray, t: float) -> np.ndarray:
        """``image`` with the time and the floor's friction under the robot at its top."""
        assert self.floor is not None
        from PIL import Image, ImageDraw, ImageFont

        schedule, terrain = self.floor
        mu = terrain.foot(where, np.zeros(2), schedule.at(t))  # at the point under the CoM
        text = f"t = {t:5.2f} s   floor mu {mu:.2f} under the robot"
        size = max(10, self.height // 28)
        try:
            font: Any = ImageFont.load_default(size=size)
        except TypeError:  # Pillow < 10.1: the fixed bitmap font
            font = ImageFont.load_default()
        picture = Image.fromarray(image)
        draw = ImageDraw.Draw(picture)
        box = draw.textbbox((8, 6), text, font=font)
        draw.rectangle((box[0] - 4, box[1] - 3, box[2] + 4, box[3] + 3), fill=(0, 0, 0))
        draw.rectangle(
            (box[2] + 10, box[1] - 3, box[2] + 10 + (box[3] - box[1]) + 6, box[3] + 3),
            fill=tuple(int(255 * c) for c in friction_colour(mu)[:3]),
        )  # the floor's tint, as a key
        draw.text((8, 6), text, fill=(255, 255, 255), font=font)
        return np.asarray(picture)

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
            path.parent.mkdir(parents=True, exist_ok=True)  # made only now, with the file
            writer: Any = imageio.get_writer(tmp, fps=self.fps, codec="libx264", macro_block_size=8)
            with writer as w:  # typed Any: imageio's stubs differ between versions
                for f in self.frames:
                    w.append_data(f)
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
    "friction_colour",
    "RenderingError",
    "VideoRecorder",
    "renderer",
    "side_by_side",
    "use_offscreen_gl",
]
