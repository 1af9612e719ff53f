"""Animations of a run: the hub and the deformed beam, frame by frame, as GIF or MP4.

Each frame draws the hub (a disc of radius R, or a marker when R = 0), the beam's deformed
centreline ``(R + x, K·w(x, t))`` in the hub frame, or turned by θ(t) in the inertial frame,
and the tip body. The deflection is magnified by a factor K, stated on every frame; the
default makes the largest deflection 15 % of L. The time and the named signals of interest
are printed. The frames are drawn with matplotlib's Agg canvas. A GIF is written with Pillow
(always available with matplotlib); an MP4 goes through ffmpeg, when it is on the PATH.

Examples
--------
>>> import spinbeam
>>> from spinbeam.outputs.animation import magnification
>>> r = spinbeam.run({"preset": "paper-hL0.10", "simulation": {"dt": 1e-3}})
>>> round(magnification(r), 1)
10.8
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from spinbeam.core.errors import ConfigError
from spinbeam.core.progress import Progress
from spinbeam.core.signals import SIGNALS
from spinbeam.outputs.io import atomic_write

if TYPE_CHECKING:
    from spinbeam.outputs.results import SimulationResult

__all__ = ["FRAMES", "animate", "magnification", "render_frames"]

#: The reference frames an animation can be drawn in.
FRAMES = ("hub", "inertial")
FORMATS = (".gif", ".mp4")


def magnification(result: SimulationResult, fraction: float = 0.15) -> float:
    """The deflection factor that makes the largest ``|w(L)|`` ``fraction`` of L (1 if the beam
    does not deflect, or already deflects more)."""
    length = result.case.beam.length if result.case is not None else 1.0
    peak = float(np.max(np.abs(result.tip_deflection))) if result.t.size else 0.0
    if peak <= 0.0:
        return 1.0
    return max(1.0, fraction * length / peak)


def check_animation_output(path: str | Path) -> Path:
    """The output file of an animation, checked before any work (suffix and ffmpeg)."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in FORMATS:
        raise ConfigError("--out", "a file name ending in .gif or .mp4", str(path))
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise ConfigError(
            "--out",
            "ffmpeg on the PATH for an .mp4 (install ffmpeg, or write a .gif, which needs "
            "nothing more)",
            str(path),
        )
    return p


def render_frames(
    result: SimulationResult,
    *,
    frame: str = "hub",
    scale: float | None = None,
    frames: int = 100,
    signals: Sequence[str] = ("theta", "tip_deflection"),
    size: tuple[float, float] = (5.0, 5.0),
    dpi: int = 80,
    progress: bool = False,
) -> list[NDArray[np.uint8]]:
    """The frames as RGB arrays (height × width × 3); ``progress`` reports them on stderr."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # optional
    from matplotlib.figure import Figure  # optional

    if frame not in FRAMES:
        raise ConfigError("frame", "one of " + ", ".join(map(repr, FRAMES)), frame)
    if result.case is None or result.matrices is None or not result.t.size:
        raise ConfigError("result", "a result with its case and Ritz matrices, and outputs")
    for name in signals:
        if name not in result.signals:
            raise ConfigError("signals", "signals of this result: " + ", ".join(result.signals),
                              name)  # fmt: skip
    if isinstance(frames, bool) or not isinstance(frames, int) or not 2 <= frames <= 5000:
        raise ConfigError("frames", "a whole number of frames from 2 to 5000", frames)
    factor = magnification(result) if scale is None else float(scale)
    if not np.isfinite(factor) or factor <= 0.0:
        raise ConfigError("scale", "a magnification factor > 0", scale)
    case = result.case
    length, radius = case.beam.length, case.hub.radius
    index = np.unique(np.linspace(0, result.t.size - 1, frames).round().astype(int))
    x = np.linspace(0.0, length, 41)
    w = result.deflection(x)[index] * factor
    theta = result.theta[index]
    extent = radius + 1.25 * length
    hub_radius = radius if radius > 0.0 else 0.06 * length
    out = []
    counter = Progress("spinbeam animate", len(index), unit="frame", quiet=not progress)
    fig = Figure(figsize=size, dpi=dpi, layout="constrained")
    canvas = FigureCanvasAgg(fig)
    ax = fig.subplots()
    for j, k in enumerate(index):
        ax.clear()
        ax.set_xlim(-extent, extent)
        ax.set_ylim(-extent, extent)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_yticks([])
        angle = theta[j] if frame == "inertial" else 0.0
        c, s = np.cos(angle), np.sin(angle)
        bx, by = radius + x, w[j]
        px, py = c * bx - s * by, s * bx + c * by
        hub = np.linspace(0.0, 2 * np.pi, 60)
        ax.fill(hub_radius * np.cos(hub), hub_radius * np.sin(hub), color="0.75", zorder=1)
        ax.plot([0.0, hub_radius * c], [0.0, hub_radius * s], color="0.3", lw=1.0, zorder=2)
        ax.plot(c * (radius + x), s * (radius + x), color="0.8", lw=0.8, ls=":", zorder=2)
        ax.plot(px, py, color="C0", lw=2.5, zorder=3)
        if case.tip.mass > 0.0:
            ax.plot(px[-1], py[-1], "s", color="C3", ms=8, zorder=4)
        text = [f"t = {result.t[k]:.4f} s", f"deflection × {factor:.3g}", f"{frame} frame"]
        for name in signals:
            sig = SIGNALS[name]
            value = float(result.signals[name][k])
            scale_, unit = sig.display if sig.display is not None else (1.0, sig.unit)
            text.append(f"{name} = {value * scale_:.4g} {unit}")
        ax.text(0.02, 0.98, "\n".join(text), transform=ax.transAxes, va="top", ha="left",
                fontsize="small", family="monospace")  # fmt: skip
        canvas.draw()
        out.append(np.asarray(canvas.buffer_rgba())[:, :, :3].copy())
        counter.update(1)
    counter.close()
    return out


def animate(
    result: SimulationResult,
    path: str | Path,
    *,
    frame: str = "hub",
    scale: float | None = None,
    frames: int = 100,
    fps: int = 20,
    signals: Sequence[str] = ("theta", "tip_deflection"),
    progress: bool = False,
) -> Path:
    """Write the animation of ``result`` to ``path`` (``.gif``, or ``.mp4`` with ffmpeg),
    atomically. ``frame``: ``"hub"`` (the beam seen from the turning hub) or
    ``"inertial"``; ``scale``: the deflection's magnification (default: the largest
    deflection drawn at 15 % of L); ``frames`` evenly spaced over the run at ``fps``;
    ``progress``: report the frames drawn on stderr (:class:`spinbeam.core.progress.Progress`)."""
    if not isinstance(progress, bool):
        raise ConfigError("progress", "True or False", progress)
    target = check_animation_output(path)
    if isinstance(fps, bool) or not isinstance(fps, int) or not 1 <= fps <= 120:
        raise ConfigError("fps", "a whole number of frames per second from 1 to 120", fps)
    images = render_frames(
        result, frame=frame, scale=scale, frames=frames, signals=signals, progress=progress
    )
    if target.suffix.lower() == ".gif":
        from PIL import Image  # optional (comes with matplotlib)

        pictures = [Image.fromarray(a).convert("P", palette=Image.Palette.ADAPTIVE)
                    for a in images]  # fmt: skip

        def write_gif(tmp: Path) -> None:
            pictures[0].save(tmp, format="GIF", save_all=True, append_images=pictures[1:],
                             duration=round(1000 / fps), loop=0)  # fmt: skip

        return atomic_write(target, write_gif)
    height, width = images[0].shape[:2]

    def write_mp4(tmp: Path) -> None:
        ffmpeg = shutil.which("ffmpeg")
        assert ffmpeg is not None
        with tempfile.TemporaryDirectory() as folder:
            movie = Path(folder) / "movie.mp4"
            command: list[Any] = [
                ffmpeg, "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24",
                "-s", f"{width}x{height}", "-r", str(fps), "-i", "-", "-vf",
                "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p", str(movie),
            ]  # fmt: skip
            done = subprocess.run(
                command, input=b"".join(a.tobytes() for a in images), capture_output=True
            )
            if done.returncode != 0:
                raise ConfigError("--out", "an MP4 ffmpeg can write", done.stderr.decode()[-200:])
            tmp.write_bytes(movie.read_bytes())

    return atomic_write(target, write_mp4)
