"""Every scene compiles and survives 5 s of random inputs with no MuJoCo warning and no NaN."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from vehicle.build import MODEL_DIR, TractorParams, write_model_folder
from vehicle.sim import TractorSim
from vehicle.terrain import RoadProfile, SoftSoil


def _scenes():
    return {
        "flat": dict(),
        "cleats": dict(terrain=RoadProfile.with_obstacles(
            [("cleat", 2.0, 0.03, 0.05), ("bump", 5.0, 0.06, 0.5), ("cleat", 8.0, 0.05, 0.1)])),
        "clayey_loam": dict(terrain=SoftSoil("clayey_loam")),
        "lete_sand": dict(terrain=SoftSoil("lete_sand", memory=False)),
        "plain_contacts": dict(plain_contacts=True),
        "2wd_ballast_103kPa": dict(params=TractorParams(drive="2WD", front_ballast_kg=200.0,
                                                         pressure_Pa=103e3),
                                   terrain=SoftSoil("clayey_loam")),
    }


@pytest.mark.parametrize("name", list(_scenes()))
def test_scene_steps_5s_random_inputs(name):
    """Random steering (+-0.3 rad) and drive torque (+-3 kN m) held for 0.25 s each, drawbar
    0-3 kN: after 5 s no MuJoCo warning counter is set and every state is finite."""
    rng = np.random.default_rng(1234)
    sim = TractorSim(**_scenes()[name])
    for _ in range(20):
        sim.set_steer(rng.uniform(-0.3, 0.3))
        sim.set_drive_torque(rng.uniform(-3000.0, 3000.0))
        sim.set_drawbar(rng.uniform(0.0, 3000.0))
        sim.step(250)
    assert sim.time == pytest.approx(5.0)
    assert sim.warnings() == {}
    assert np.all(np.isfinite(sim.data.qpos)) and np.all(np.isfinite(sim.data.qvel))
    assert np.all(np.isfinite(sim.wo))


def test_model_folder_is_generated_and_scenes_compile(tmp_path):
    """The Menagerie-style folder holds exactly what write_model_folder generates from the
    default TractorParams; each scene.xml (which includes the tractor) compiles and steps."""
    written = write_model_folder(tmp_path)
    for path in written:
        shipped = MODEL_DIR / path.name
        assert shipped.read_text() == path.read_text(), path.name
    for scene in sorted(Path(MODEL_DIR).glob("scene*.xml")):
        m = mujoco.MjModel.from_xml_path(str(scene))
        d = mujoco.MjData(m)
        mujoco.mj_step(m, d, 100)
        assert np.all(np.isfinite(d.qpos))
        assert m.nbody == 17  # world, chassis, axle, 2 knuckles, 4 x (rim, carrier, belt)
    assert (MODEL_DIR / "README.md").is_file()
