"""Viewer: the MuJoCo passive viewer (interactive) or an offscreen-rendered image sequence.

Both drive the tractor with the compiled tire forces; neither is needed by the tests. The
offscreen renderer needs a GL context (``MUJOCO_GL=egl`` or ``osmesa`` on a headless machine);
without one a clear error is raised.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["view", "render_frames"]


def _terrain(name: str):
    from .terrain import RoadProfile, SoftSoil

    if name == "flat":
        return None
    if name == "cleats":
        return RoadProfile.with_obstacles([("cleat", 3.0, 0.03, 0.05), ("bump", 6.0, 0.06, 0.5)])
    return SoftSoil(name)


def render_frames(sim, duration_s: float, fps: float, out_dir, width: int = 640,
                  height: int = 360) -> list[Path]:
    """Step ``sim`` for ``duration_s`` and write a PNG every ``1/fps`` s into ``out_dir``
    (tracking camera on the chassis). Raises RuntimeError without a GL context."""
    import mujoco
    import numpy as np

    # the model file has no lights (the scene has); light the offscreen view with the headlight
    sim.model.vis.headlight.ambient[:] = 0.45
    sim.model.vis.headlight.diffuse[:] = 0.7
    try:
        renderer = mujoco.Renderer(sim.model, height=height, width=width)
    except Exception as exc:  # no GL context on this machine
        raise RuntimeError(f"offscreen rendering needs a GL context (set MUJOCO_GL=egl or "
                           f"osmesa): {exc}") from None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    cam.trackbodyid = sim.model.body("chassis").id
    cam.distance, cam.azimuth, cam.elevation = 6.0, 135.0, -15.0
    every = max(1, int(round(1.0 / (fps * sim.model.opt.timestep))))
    paths = []
    n = int(round(duration_s / sim.model.opt.timestep))
    for k in range(0, n, every):
        sim.step(every)
        renderer.update_scene(sim.data, camera=cam)
        img = renderer.render()
        p = out / f"frame_{len(paths):05d}.png"
        plt.imsave(p, np.asarray(img))
        paths.append(p)
    renderer.close()
    return paths


def view(params=None, *, terrain: str = "flat", speed_m_per_s: float = 1.5,
         duration_s: float = 5.0, fps: float = 25.0, interactive: bool = False,
         out_dir="vehicle_out") -> int:
    """Drive straight at ``speed`` on ``terrain``; interactive viewer or image sequence."""
    from .sim import TractorSim

    sim = TractorSim(params, _terrain(terrain))
    sim.place(0.0, speed_m_per_s=speed_m_per_s)
    sim.set_wheel_speed(speed_m_per_s)
    if interactive:
        import time

        import mujoco.viewer

        with mujoco.viewer.launch_passive(sim.model, sim.data) as v:
            t0 = time.perf_counter()
            while v.is_running() and sim.time < duration_s:
                sim.step(10)
                v.sync()
                lag = sim.time - (time.perf_counter() - t0)
                if lag > 0:
                    time.sleep(lag)
        return 0
    paths = render_frames(sim, duration_s, fps, Path(out_dir) / "frames")
    print(f"view: wrote {len(paths)} frames to {Path(out_dir) / 'frames'}")
    return 0
