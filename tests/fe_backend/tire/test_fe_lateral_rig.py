"""The lateral rig measures what its definition says, on a closed-form elastic stand-in.

The stand-in "tire" is a rubber block (``b x b`` footprint, height ``h``) whose top face is
the rim's tied node set and whose bottom face is the contact surface. Pressed on the rigid
ground and driven sideways with the rim's rotations held (the lateral rig's displacement
control, :func:`fe_backend.rigs.longitudinal.tangential_result` through
``LateralStiffnessRig(control="displacement")``), the block is in simple shear between two
parallel faces: ``k_block = mu b^2 / h`` (uniform strain: exact for the hexahedra, the
patch test), less the bending of a clamped-guided block (``h^3 / (12 E I)`` in series,
``E = 2 mu (1 + nu)``, ``I = b^4 / 12``: 1.4 %) and less the Haringx effect of the vertical
load ``P`` on a sheared column (``(mu b^2 - P) / h``). The ground's tangential penalty
springs (stick, ``k_t`` per contact node, :mod:`fe_backend.contact.rigid`) are in series.
The rig's ``k_l`` (steady force at the ground plate over the rim's lateral travel) must equal
``1 / (1 / k_block + 1 / sum k_t)`` if it measures force and rim-to-ground displacement as
Eq. 3-4 defines them.
"""

from __future__ import annotations

import numpy as np
import pytest

from fe_backend.rigs import LateralStiffnessRig
from fe_backend.tire.materials import FibreLayer, IsotropicSheet, Laminate, MooneyRivlin
from fe_backend.tire.mesh import MeshResolution, TireGeometry, TireMesh
from fe_backend.tire.model import TireFEModel

B_M, H_M, N_XY, N_Z = 0.10, 0.02, 4, 2
MU_PA, NU = 0.25e6, 0.45


def block_tire() -> TireFEModel:
    """The rubber block as a TireFEModel (part 1; no membranes): top nodes tied to the rim at
    0.40 m above the block's bottom, bottom nodes in contact."""
    g = np.linspace(-B_M / 2, B_M / 2, N_XY + 1)
    z = np.linspace(-0.40 - H_M, -0.40, N_Z + 1)
    X = np.array([[x, y, zz] for zz in z for y in g for x in g])
    idx = np.arange(len(X)).reshape(N_Z + 1, N_XY + 1, N_XY + 1)
    hexes = []
    for k in range(N_Z):
        for j in range(N_XY):
            for i in range(N_XY):
                a = [idx[k, j, i], idx[k, j, i + 1], idx[k, j + 1, i + 1], idx[k, j + 1, i]]
                t = [idx[k + 1, j, i], idx[k + 1, j, i + 1], idx[k + 1, j + 1, i + 1],
                     idx[k + 1, j + 1, i]]
                hexes.append(a + t)
    mesh = TireMesh(X=X, hex_conn=np.array(hexes), hex_part=np.ones(len(hexes), dtype=int),
                    tri_conn=np.zeros((0, 3), dtype=int), tri_part=np.zeros(0, dtype=int),
                    tri_direction=np.zeros((0, 3)), bead_nodes=idx[-1].ravel(),
                    surface_nodes=idx[0].ravel(), geometry=TireGeometry.hlfs(lug_count=0),
                    resolution=MeshResolution(8, 6))
    c = MU_PA / 4  # C10 = C01: mu = 2 (C10 + C01)
    rubber = {1: MooneyRivlin(c, c, NU, 1100.0, "block")}
    sheet = Laminate((IsotropicSheet(1e6, 0.3, 1e-3), FibreLayer(1e6, 0.0, 0.0, 1e-3)), 1000.0)
    return TireFEModel(mesh=mesh, rubber=rubber, laminates={6: sheet}, rim_mass_kg=10.0,
                       rim_inertia_kg_m2=np.eye(3))


def test_lateral_rig_on_a_sheared_block_measures_force_over_rim_to_ground_displacement():
    """``k_l`` of the displacement-controlled lateral rig on the block equals the closed form
    (shear, bending and Haringx terms, contact springs in series) within 4 % (measured
    83.79 against 83.54 kN/m: +0.3 %; the block alone 118.4 kN/m, the contact springs 284
    kN/m); the vertical load is held within 10 % while the block is sheared; the energy
    balance closes within 2 %. With the block four times stiffer (mu = 1 MPa) the measured
    value falls 11 % below the closed form: the contact springs are proportional to the node
    masses (a corner node has a quarter of an interior node's), so a stiff block on them is
    no longer sheared uniformly; this stand-in keeps the block softer than the springs."""
    P, F = 100.0, 60.0
    rig = LateralStiffnessRig(pressure_Pa=193e3, load_N=P, lateral_force_N=F,
                              control="displacement", speed_m_per_s=0.02, hold_s=0.02,
                              release_s=0.0, press_speed_m_per_s=0.05, inflation_s=0.005,
                              settle_s=0.005, inflation_alpha_per_s=300.0,
                              sidewall_alpha_per_s=0.0, threads=1)
    tire = block_tire()
    out = rig.run(tire)
    run = out["run"]
    assert run["reached_load"] and run["reached_force"]
    assert run["energy_balance_error_1"] < 0.02
    assert run["ground_fz_hold_N"] == pytest.approx(P, rel=0.10)
    A = B_M * B_M
    E = 2 * MU_PA * (1 + NU)
    flex = H_M / (MU_PA * A - P) + H_M**3 / (12 * E * B_M**4 / 12)
    # the ground's stick springs: k_t = k_n of the stable penalty (k_t_ratio 1) per node
    from fe_backend.contact import stable_penalty
    from fe_backend.tire.solver import ExplicitSolver

    solver = ExplicitSolver(tire.explicit_model(), threads=1)
    kt = stable_penalty(solver.mass[tire.mesh.surface_nodes], solver.dt, 0.1).sum()
    k_closed = 1.0 / (flex + 1.0 / kt)
    assert out["k_l_N_per_m"] == pytest.approx(k_closed, rel=0.04)


def test_dynamic_relaxation_settles_the_held_force_to_the_static_closed_form():
    """With mass-proportional damping on every node from the end of the press
    (``relaxation_alpha_per_s``: dynamic relaxation), the block's held force settles: over
    the last half of the hold it varies by less than 1 % of its mean, and ``k_l`` still
    equals the closed form of the test above within 4 % (a node at rest feels no damping
    force, so the static state is not changed). The force-controlled step-release test
    refuses it: there the damping would change the free release the test measures."""
    P, F = 100.0, 60.0
    kw = dict(pressure_Pa=193e3, load_N=P, lateral_force_N=F, speed_m_per_s=0.02,
              hold_s=0.04, release_s=0.0, press_speed_m_per_s=0.05, inflation_s=0.005,
              settle_s=0.005, inflation_alpha_per_s=300.0, sidewall_alpha_per_s=0.0,
              threads=1)
    out = LateralStiffnessRig(control="displacement", relaxation_alpha_per_s=300.0,
                              **kw).run(block_tire())
    run, h = out["run"], out["history"]
    assert run["reached_force"] and run["energy_balance_error_1"] < 0.02
    t_end = run["t_stop_s"] + kw["hold_s"]
    late = (h["t_s"] >= t_end - kw["hold_s"] / 2) & (h["t_s"] <= t_end)
    f = h["force_N"][late]
    assert late.sum() >= 10 and np.ptp(f) < 0.01 * abs(f.mean())
    A = B_M * B_M
    E = 2 * MU_PA * (1 + NU)
    flex = H_M / (MU_PA * A - P) + H_M**3 / (12 * E * B_M**4 / 12)
    from fe_backend.contact import stable_penalty
    from fe_backend.tire.solver import ExplicitSolver

    tire = block_tire()
    solver = ExplicitSolver(tire.explicit_model(), threads=1)
    kt = stable_penalty(solver.mass[tire.mesh.surface_nodes], solver.dt, 0.1).sum()
    assert out["k_l_N_per_m"] == pytest.approx(1.0 / (flex + 1.0 / kt), rel=0.04)
    with pytest.raises(ValueError, match="relaxation_alpha_per_s.*displacement"):
        LateralStiffnessRig(control="force", relaxation_alpha_per_s=300.0, **kw)
    with pytest.raises(ValueError, match="relaxation_alpha_per_s"):
        LateralStiffnessRig(control="displacement", relaxation_alpha_per_s=-1.0, **kw)
