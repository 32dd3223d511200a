"""Offscreen image sequence of a study run, where a GL context exists (EGL); skipped without.
No display is needed."""

import os
import subprocess
import sys

import pytest


def test_offscreen_frames(tmp_path):
    """``rigidring vehicle view`` renders 0.4 s at 10 frames/s: 4 PNG frames of 640 x 360."""
    pytest.importorskip("matplotlib")
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    code = ("import sys; from rigidring.cli import main; sys.exit(main(['vehicle', 'view', "
            f"'--duration-s', '0.4', '--fps', '10', '--out', {str(tmp_path)!r}]))")
    p = subprocess.run([sys.executable, "-W", "ignore", "-c", code], env=env,
                       capture_output=True, text=True, timeout=300)
    if p.returncode != 0 and ("GL context" in p.stderr or "GL" in p.stderr):
        pytest.skip(f"no GL context: {p.stderr.strip().splitlines()[-1]}")
    assert p.returncode == 0, p.stderr
    frames = sorted((tmp_path / "frames").glob("frame_*.png"))
    assert len(frames) == 4
    import matplotlib.image as mpimg

    img = mpimg.imread(frames[-1])
    assert img.shape[:2] == (360, 640)
    assert img.std() > 0.01  # not a blank frame
