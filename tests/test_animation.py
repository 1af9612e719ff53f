"""Animations: decoded frame by frame; MP4 through ffmpeg, or a clear message without it."""

import itertools
import shutil

import numpy as np
import pytest
from PIL import Image

import spinbeam


@pytest.fixture(scope="module")
def result():
    return spinbeam.run(
        {"preset": "paper-hL0.10", "model": {"terms": 6}, "simulation": {"dt": 1e-3}}
    )


def _frames(path):
    image = Image.open(path)
    out = []
    for k in range(image.n_frames):
        image.seek(k)
        out.append(np.asarray(image.convert("RGB"), dtype=float))
    return out


@pytest.mark.parametrize("frame", ["hub", "inertial"])
def test_gif_frames_show_the_moving_beam(result, tmp_path, frame):
    path = result.animate(tmp_path / "run.gif", frame=frame, frames=12, fps=10)
    frames = _frames(path)
    assert len(frames) == 12
    assert all(f.std() > 5.0 for f in frames)  # every frame has a picture
    changes = [np.abs(b - a).mean() for a, b in itertools.pairwise(frames)]
    assert max(changes) > 0.05  # the beam moves
    if frame == "inertial":  # the hub turns by π/2: the first and last frames differ a lot
        assert np.abs(frames[-1] - frames[0]).mean() > 1.0


def test_the_magnification_is_stated_and_follows_the_default(result):
    from spinbeam.outputs.animation import magnification

    peak = np.abs(result.tip_deflection).max()
    assert magnification(result) * peak == pytest.approx(0.15 * result.case.beam.length)


def test_animate_command_from_a_saved_result(result, tmp_path, cli):
    saved = result.save(tmp_path / "run")
    out = tmp_path / "run.gif"
    r = cli("animate", "--result", saved, "--out", out, "--frames", "6", "--scale", "20")
    assert r.returncode == 0, r.stderr
    assert "deflection × 20" in r.stdout
    assert Image.open(out).n_frames == 6


def test_mp4_without_ffmpeg_is_a_clear_error(tmp_path, cli, monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    out = tmp_path / "run.mp4"
    r = cli("animate", "--preset", "paper-hL0.10", "--out", out)
    assert r.returncode == 2 and "ffmpeg on the PATH" in r.stderr
    assert not out.exists()


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not on the PATH")
def test_mp4_with_ffmpeg(result, tmp_path):
    path = result.animate(tmp_path / "run.mp4", frames=10)
    assert path.stat().st_size > 1000 and path.read_bytes()[4:8] == b"ftyp"


def test_bad_animation_options(result, tmp_path):
    with pytest.raises(spinbeam.ConfigError, match="frame"):
        result.animate(tmp_path / "a.gif", frame="rotor")
    with pytest.raises(spinbeam.ConfigError, match="signals"):
        result.animate(tmp_path / "a.gif", signals=["load_work"])
    with pytest.raises(spinbeam.ConfigError, match=r"\.gif or \.mp4"):
        result.animate(tmp_path / "a.avi")
