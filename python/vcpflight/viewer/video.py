"""Video / GIF export of a replay: matplotlib's 3D axes and animation writers, a fixed camera.

MP4 goes through ffmpeg (Debian's ``ffmpeg``; H.264, yuv420p, so any player shows it); GIF
through Pillow (matplotlib's own dependency). Frame k shows simulated time t_0 + k speed / fps,
so a run of duration D gives round(D / speed * fps) + 1 frames and a video (D / speed) s long.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .data import ReplayRun, decimate
from .page import BODY_GEOMETRY_MM, COLORS, RunLike, as_runs

__all__ = ["write_video", "video_frame_times"]


def video_frame_times(t_start: float, t_end: float, speed: float, fps: float) -> np.ndarray:
    """The simulated times [s] of the frames: t_start + k speed / fps, k = 0 ... round((t_end - t_start) fps / speed)."""
    count = int(round((t_end - t_start) * fps / speed)) + 1
    return t_start + np.arange(count) * (speed / fps)


def _body_points(geometry: dict[str, float], scale: float) -> dict[str, np.ndarray]:
    """Body-frame outlines [m]: the airframe's axis, the two wing polygons and the axes' tips."""
    g = {k: v * 1e-3 * scale for k, v in geometry.items()}
    frame = np.array([[0, 0, g["body_top"] - g["body_height"]], [0, 0, g["body_top"]]])
    s = np.linspace(0.0, 1.0, 13)
    chord = g["wing_chord"] * np.sin(np.pi * (0.15 + 0.85 * s)) ** 0.6
    wings = []
    for side in (1.0, -1.0):
        y = side * (g["hinge_offset"] + g["wing_span"] * s)
        lead = np.stack([np.zeros_like(y), y, np.full_like(y, g["leading_edge_z"])], axis=1)
        trail = lead[::-1].copy()
        trail[:, 2] -= chord[::-1]
        wings.append(np.concatenate([lead, trail]))
    return {"frame": frame, "wings": wings, "axes": np.eye(3) * g["axis_length"]}


def write_video(
    runs: RunLike | Sequence[RunLike],
    path: str | Path,
    *,
    labels: Sequence[str] | None = None,
    speed: float = 0.25,
    fps: float = 30.0,
    t_start: float | None = None,
    t_end: float | None = None,
    size: tuple[int, int] = (1280, 720),
    body_scale: float = 1.0,
    thrust_scale: float = 5e-4,
    elev: float = 22.0,
    azim: float = -58.0,
    title: str | None = None,
) -> Path:
    """Render the replay of ``runs`` to an ``.mp4`` (ffmpeg) or ``.gif`` (Pillow) file.

    Parameters
    ----------
    runs : one or several runs (``.npz`` paths, :class:`ReplayRun`, :class:`vcpflight.SimulationResult`),
        overlaid in one scene.
    path : the output file; its suffix (``.mp4`` or ``.gif``) picks the format.
    speed : simulated seconds per second of video (0.25: four times slower than real time).
    fps : video frames per second.
    t_start, t_end : the simulated interval shown [s] (default: the runs' whole span).
    size : (width, height) in pixels (even numbers for MP4).
    body_scale : magnification of the airframe and wings (1: to scale).
    thrust_scale : thrust arrow length per unit thrust [m per m/s^2].
    elev, azim : the fixed camera's elevation and azimuth [deg] (matplotlib's view_init).
    title : text at the top (default: the run labels).

    Returns the path written. The time overlay reads "t = ... s" and the speed-up.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".mp4", ".gif"):
        raise ValueError(f"video path must end in .mp4 or .gif, got {str(path)!r}")
    for name, value in (
        ("speed", speed),
        ("fps", fps),
        ("body_scale", body_scale),
        ("thrust_scale", thrust_scale),
    ):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be finite and > 0, got {value}")
    width, height = (int(size[0]), int(size[1]))
    if width < 16 or height < 16 or (suffix == ".mp4" and (width % 2 or height % 2)):
        raise ValueError(f"size must be at least 16 x 16 pixels (even for .mp4), got {size}")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise RuntimeError(
            "MP4 export needs ffmpeg: apt-get install ffmpeg (scripts/setup.sh does), or write a .gif"
        )
    loaded: list[ReplayRun] = [decimate(r, 20000, 1000.0) for r in as_runs(runs, labels)]
    lo_t = min(float(r.t[0]) for r in loaded) if t_start is None else float(t_start)
    hi_t = max(float(r.t[-1]) for r in loaded) if t_end is None else float(t_end)
    if not hi_t > lo_t:
        raise ValueError(f"t_end must be > t_start, got t_start = {lo_t}, t_end = {hi_t}")
    times = video_frame_times(lo_t, hi_t, speed, fps)

    dpi = 100
    fig = plt.figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    ax = fig.add_axes((0.0, 0.05, 1.0, 0.86), projection="3d")  # room for the tick labels and the title line
    pts = np.concatenate(
        [np.concatenate([r.r, r.vcp] + ([r.phi] if r.phi is not None else [])) for r in loaded]
    )
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    lo[2] = min(lo[2], 0.0)
    mid, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 0.025) * 1.05
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(max(lo[2], mid[2] - half), max(lo[2], mid[2] - half) + 2 * half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=elev, azim=azim)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    body = _body_points(BODY_GEOMETRY_MM, body_scale)

    artists: list[dict[str, Any]] = []
    for i, r in enumerate(loaded):
        c = COLORS[i % len(COLORS)]
        a: dict[str, Any] = {"run": r}
        if r.phi is not None:
            ax.plot(*r.phi.T, color="#d62728", lw=0.8, alpha=0.6)
            (a["ref"],) = ax.plot([], [], [], "o", color="#d62728", ms=4)
        (a["com"],) = ax.plot([], [], [], ":", color="#555555", lw=0.9)
        (a["vcp"],) = ax.plot([], [], [], color=c, lw=1.3, label=r.label)
        (a["frame"],) = ax.plot([], [], [], color=c, lw=4, solid_capstyle="butt")
        (a["rod"],) = ax.plot([], [], [], color="#777777", lw=1)
        (a["thrust"],) = ax.plot([], [], [], color="#e07b00", lw=2)
        a["axes"] = [ax.plot([], [], [], color=col, lw=1.2)[0] for col in ("r", "g", "b")]
        a["wings"] = Poly3DCollection(
            [w for w in body["wings"]], facecolor="#8fa8c8", edgecolor="#4a5f7a", alpha=0.8, lw=0.5
        )
        ax.add_collection3d(a["wings"])
        artists.append(a)
    ax.legend(loc="upper left", fontsize=9, frameon=False)
    fig.text(0.01, 0.965, title or "vcpflight replay: " + ", ".join(r.label for r in loaded), fontsize=11)
    clock = fig.text(0.99, 0.965, "", ha="right", fontsize=12, family="monospace")

    def draw(k: int) -> list[Any]:
        t = times[k]
        for a in artists:
            r: ReplayRun = a["run"]
            i = int(np.clip(np.searchsorted(r.t, t, side="right") - 1, 0, len(r.t) - 1))
            R, p = r.R[i], r.r[i]

            def world(q: np.ndarray, R=R, p=p) -> np.ndarray:
                return q @ R.T + p

            a["com"].set_data_3d(*r.r[: i + 1].T)
            vcp = r.vcp
            a["vcp"].set_data_3d(*vcp[: i + 1].T)
            a["frame"].set_data_3d(*world(body["frame"]).T)
            a["rod"].set_data_3d(*np.stack([p, vcp[i]]).T)
            for j, line in enumerate(a["axes"]):
                line.set_data_3d(*np.stack([p, world(body["axes"][j])]).T)
            wings = body["wings"]
            if r.wing_stroke is not None:
                # a positive stroke sweeps a wing forward, towards body +x (mirrored for the right wing)
                wings = [
                    _stroke(w, r.wing_stroke[i, j] * (-1 if j == 0 else 1), w[0]) for j, w in enumerate(wings)
                ]
            a["wings"].set_verts([world(w) for w in wings])
            if r.thrust is not None:
                cop = p + R[:, 2] * r.l  # drawn from the wings' centre of pressure, as on the page
                a["thrust"].set_data_3d(*np.stack([cop, cop + R[:, 2] * r.thrust[i] * thrust_scale]).T)
            if "ref" in a:
                a["ref"].set_data_3d([r.phi[i, 0]], [r.phi[i, 1]], [r.phi[i, 2]])
        clock.set_text(
            f"t = {t:6.3f} s   ({speed:g}x)" + (f"   body x{body_scale:g}" if body_scale != 1 else "")
        )
        return []

    if suffix == ".mp4":
        writer: Any = animation.FFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])
    else:
        writer = animation.PillowWriter(fps=fps)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with writer.saving(fig, str(path), dpi):
            for k in range(len(times)):
                draw(k)
                writer.grab_frame()
    finally:
        plt.close(fig)
    return path


def _stroke(points: np.ndarray, angle: float, hinge: np.ndarray) -> np.ndarray:
    """Rotate body-frame points by ``angle`` [rad] about the body-z line through ``hinge`` (a wing's stroke)."""
    c, s = math.cos(angle), math.sin(angle)
    return (points - hinge) @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]).T + hinge
