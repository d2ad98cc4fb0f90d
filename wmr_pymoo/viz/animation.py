"""The robot driving its trajectory among the (moving) obstacles, as a GIF or an MP4."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

from wmr_pymoo.output.atomic import atomic_output
from wmr_pymoo.validation import plain
from wmr_pymoo.viz.scene import draw_scene, move_patch, move_robot, obstacle_patch, robot_patch

__all__ = ["animate", "animation_frames"]


def animation_frames(samples, fps: float, max_frames: int = 300) -> np.ndarray:
    """Frame times: ``fps`` frames per second of trajectory time, at most ``max_frames``."""
    T = float(samples.t[-1])
    n = int(min(max_frames, max(2, np.ceil(T * fps) + 1)))
    return np.linspace(0.0, T, n)


def animate(scene, samples, path, fps: float = 10.0, max_frames: int = 300, interval_ms: int = 50) -> Path:
    """Animate the robot driving ``samples`` among the (moving) obstacles to a GIF or an MP4.

    GIF through Pillow; ``.mp4`` needs ffmpeg (``matplotlib.animation.FFMpegWriter.isAvailable()``).
    The file is written atomically.  Frame i shows the robot and the moving items at time
    ``animation_frames(samples, fps, max_frames)[i]``.
    """
    from matplotlib import animation

    path = Path(path)
    if path.suffix not in (".gif", ".mp4"):
        raise ValueError(f"animation file must end in .gif or .mp4, got {plain(path.name)}")
    if path.suffix == ".mp4" and not animation.FFMpegWriter.isAvailable():
        raise ValueError("MP4 needs ffmpeg, which is not installed; write a .gif instead")
    frames = animation_frames(samples, fps, max_frames)
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_scene(ax, scene, [0.0], obstacles=False)
    ax.plot(samples.x, samples.y, color="0.6", lw=1, ls="--")
    obstacle_patches = []
    for ob in scene.obstacles:
        patch = obstacle_patch(ob, 0.0, fc="0.35", ec="k", lw=0.5, alpha=0.85)
        ax.add_patch(patch)
        obstacle_patches.append((ob, patch))
    robot = robot_patch(scene.robot, samples.x[0], samples.y[0], samples.theta[0], fc="tab:blue", alpha=0.35,
                        ec="tab:blue")
    ax.add_patch(robot)
    heading, = ax.plot([], [], color="tab:blue", lw=2)
    goal, = ax.plot([], [], "*", color="tab:red", ms=14)
    label = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=9)

    def update(i):
        t = frames[i]
        k = int(np.clip(np.searchsorted(samples.t, t), 0, len(samples.t) - 1))
        x, y, th = samples.x[k], samples.y[k], samples.theta[k]
        move_robot(robot, scene.robot, x, y, th)
        r = scene.robot.radius
        heading.set_data([x, x + r * np.cos(th)], [y, y + r * np.sin(th)])
        for ob, patch in obstacle_patches:
            move_patch(patch, ob, t)
        g = scene.goal_at(t) if np.any(scene.goal_velocity) else scene.goal
        goal.set_data([g[0]], [g[1]])
        label.set_text(f"t = {t:5.1f} s   v = {samples.v[k]:.3f} m/s")
        return [robot, heading, goal, label] + [p for _, p in obstacle_patches]

    anim = animation.FuncAnimation(fig, update, frames=len(frames), interval=interval_ms, blit=False)
    writer = animation.PillowWriter(fps=1000.0 / interval_ms) if path.suffix == ".gif" \
        else animation.FFMpegWriter(fps=1000.0 / interval_ms)
    try:
        with atomic_output(path) as tmp:
            anim.save(tmp, writer=writer)
    finally:
        plt.close(fig)
    return path
