"""Lateral stiffness on rigid ground: lateral spindle load, hold, release (Sharifi 2020,
Sec. 3.3.1 and Sec. 6.3, Eq. 6-36 to 6-43).

Stages: inflate (rim held), press to the vertical load (rim pressed at constant speed), then
the rim is held vertically by the constant load (free in z), freed laterally (y), and a
lateral force ramps smoothly to ``lateral_force_N`` over ``ramp_s``, is held for ``hold_s``
and released (set to zero) for ``release_s`` while the wheel oscillates laterally. Rotations
and the longitudinal dof stay held, as in the study. ``k_l`` = force / steady lateral
displacement at the end of the hold; the record (kind ``lateral_step_release``: ``force``,
``y``; rig ``mass_kg`` = the oscillating wheel mass) gives ``k_l`` and ``c_l`` through
``identify``.

``control="displacement"`` measures the same static ``k_l`` without the free rim's lateral
ringing (about 13 Hz with the wheel mass on a 300 N/mm tire, barely damped: a force-loaded
free rim needs a long hold before its displacement is steady): the rim (vertical dof held at
the pressed height, rotations held) moves laterally at ``speed_m_per_s`` [0.05 m/s] until the
ground's lateral reaction reaches ``lateral_force_N``, is held for ``hold_s``, then released
(freed with no load) for ``release_s``. Quasi-static force- and displacement-controlled paths
follow the same static curve, so ``k_l`` = steady hold force / held displacement is the
study's Eq. 3-4 / 6-36 (see :mod:`fe_backend.rigs.longitudinal`, which shares the stages). The
calibration (:mod:`fe_backend.tire.calibrate`) uses it with the validation load of Sec. 3.3
(400 N at 5895 N, 193 kPa).

What the measured quantity is. The study's ``k_l`` (Eq. 3-4, 6-36) is the force applied at
the spindle over the spindle's steady lateral displacement, the wheel on rigid ground with
its rotations held: the whole tire's lateral stiffness (sidewall and tread in series), which
is what this rig measures (rim-to-ground displacement). Its Sec. 3.3.3 value, 288 N/mm at
400 N, is the Table 6-12 value at 1500 N (287.9 kN/m: 1500 N / 5.21 mm), which the text notes
("the lateral load does not change the lateral stiffness"); the measured 305 N/mm is the
manufacturer's. In the study's own rigid-ring parameters at 193 kPa (Table 6-10 ``k_by`` 1250
kN/m, Table 6-11 ``k_bgamma`` 206.6 kN m/rad, both from 15 kN loads) the sidewall share in
series, ``1 / (1 / k_by + R^2 / k_bgamma)`` with ``R`` about 0.39 m, is about 650 N/mm, so
its tread-and-contact share is about 520 N/mm: each is about twice the FE tire's here.

Diagnosis of the FE tire's lateral deficit (issue #4; :func:`lateral_compliance_split`,
coarse mesh, 10 us mass scaling, 193 kPa, 5895 N, 400 N, printed cards with a 35 deg crown
angle; figures measured 13 Dec 2026 on a loaded machine). With the earlier geometry (6.00 in
rim, bead tied only at the seat): ``k_l`` 138.0 N/mm = sidewall share 259 N/mm in series with
tread share 296 N/mm (contact slip: about 2800 N/mm, no node at the Coulomb limit). Each
share alone is below the 305 N/mm target, so no single change can close the gap:

* sidewall share (rim relative to the carcass under the contact: belt ring translation and
  tilt). The carcass is a membrane, so its lateral stiffness is the inflation pressure's
  geometric stiffness (closed form for an inflated tube: ``tests/fe_backend/tire/
  test_fe_lateral_membrane.py``) plus the membrane's in-plane stiffness where the deformation
  varies around the wheel: it rises with pressure (167, 259, 290 N/mm at 103, 193, 275 kPa;
  ``k_l`` 105.3, 138.0, 142.5) and with the carcass membrane stiffness (layer thicknesses
  doubled: 399 N/mm, ``k_l`` 164.4, +19 %). Geometry: the 7.00 in rim instead of 6.00 in:
  ``k_l`` 155.3 (+12.5 %; 5.00 in: 129.1), the lower sidewall tied to the rim flange up to
  25 mm: 152.9 (+10.8 %, sidewall share 317). No effect: sidewall rubber 16 mm instead of 8
  (138.8), a rounder section (shape exponent 2.5: 135.4), the belt plies' card-7 cord modulus
  and shear modulus exchanged (139.3; the printed card has E = 1 MPa, G = 600 MPa), the
  crown angle (35 -> 38 deg: 0.0 %).
* tread share (carcass under the contact relative to the contact surface): 296 N/mm with the
  lugs, 1096 N/mm without (``k_l`` 190.2): the 30 mm lugs, loaded at their tips, shear and
  rock on the printed under-tread card (card 2: shear modulus 0.47 MPa, 13 times softer than
  the tread compound). The hexahedron rule does not change it (selectively reduced lugs:
  131.0, lugs and under tread: 133.7 N/mm); tread rubber x1.35: +6.8 % (last session).
* not the rig: friction 2.0 instead of 0.8 gives 138.4, a 4 times slower drive with a twice
  longer hold 136.7 (quasi-static within 1 %), the vertical force stays within 2 % of the
  load.

Session 5 (13 Dec 2026; ``examples/fe_lateral_structure.py``: one structural assumption changed
at a time, the calibration's measured-condition rigs :class:`fe_backend.tire.calibrate.
RigSettings`, coarse mesh, selectively integrated lugs, 10 us mass scaling, crown 35 deg;
k_tot by Eq. 6-1 at 103 kPa; loaded machine; 10 us mass scaling and a 15 ms hold without
dynamic relaxation: the k_l figures of this paragraph carry the hold's ringing, up to +-10 %,
and are superseded by the session-7 figures in :mod:`fe_backend.tire.calibrate`). In N/mm,
k_tot / k_l (sidewall share, tread share) / k_cx, measured 250 / 305 / 302:

* shipped model: 254.9 / 160.5 (303, 348) / 209.9; contact share 17400 (no slip): both
  shares are about half of what 305 N/mm in series needs (about 600 each);
* under-tread card 2 as stiff as the tread card (x13.2; printed G 0.47 MPa, a suspect card):
  341.5 / 272.5 (495, 665) / 356.5. The only change that moves both shares: the lugs stop
  rocking on the soft base (tread share x1.9) and the crown band (carcass, plies and 15 mm of
  under tread) gains lateral bending stiffness, so the lateral load spreads over more of the
  sidewall (sidewall share x1.6). It stiffens the vertical by 34 % too (the soft base is a
  quarter of the vertical compliance at 6 kN);
* lower sidewall tied to the rim up to 50 mm (25 mm shipped; on coarse the station at 47 mm
  is tied as well): 262.9 / 182.8 (384, 355) / 219.2: the sidewall share alone, +27 %, for
  +3 % vertical: the flange/bead tie is a lateral lever that barely touches k_tot.

Printed in the study: the dimensions, the lug pattern, every material card (Tables 3-1..3-4,
including the 0.47 MPa under tread and the 0/90 deg carcass layers), membrane elements for the
carcass and plies (no bending stiffness: Sec. 3.2.2), beams for the beads and a rigid rim.
Ours: rim width (W7), flange tie height (25 mm), sidewall rubber (8 mm) and tread base (15 mm)
thicknesses, section shape, carcass and ply layer thicknesses (1 and 2 mm), the 35 deg crown
angle. The FE tire's mass, 25.3 kg against the printed 37.2 kg (the study's FE model 38.0),
says the unprinted thicknesses hold too little material: about 12 kg of structure is missing
(the under tread at the text's 1224 kg/m^3 instead of the card's 596 adds 3.5 kg, the carcass
stack twice as thick 4.8 kg, 16 mm sidewall rubber 3.6 kg). On the coarse mesh each lug is
two face-disconnected blocks of two cells (84 blocks for 42 lugs; on ``standard`` each lug is
one block of 11 cells), so the lug halves can rock separately; what that does to the tread
share is not measured (the standard mesh, with whole lugs, gives a lower k_cx: 124 against
202 N/mm, issue #4's open mesh-convergence question).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ..tire.model import TireFEModel
from ..tire.solver import smooth_ramp
from ._ground import pressed_session, steady_hold
from .longitudinal import (_check_positive, _check_relaxation, series_shares,
                           tangential_result)
from .vertical import _jsonable, _make_record

__all__ = ["LateralStiffnessRig", "lateral_compliance_split"]


@dataclass
class LateralStiffnessRig:
    """Lateral step-release test on rigid ground.

    Parameters
    ----------
    pressure_Pa : float (Pa), default 193e3
    load_N : float (N), default 5895 (the study's validation load)
    lateral_force_N : float (N), default 1500 (Sec. 6.3; Sec. 3.3 validation uses 400)
    ramp_s, hold_s, release_s : float (s), defaults 0.03, 0.10, 0.15
        Force ramp (force control only), hold and release durations.
    friction_1 : float (1), default 0.8
    target_dt_s : float (s), optional (mass scaling)
    threads : int, optional
    output_interval_s : float (s), default 5e-4
    control : ``"force"`` (default, the study's procedure) or ``"displacement"``
    speed_m_per_s, blend_s : float (m/s, s), defaults 0.05, 0.005
        Lateral rim speed and its smooth start (displacement control only).
    press_speed_m_per_s : float (m/s), default 0.25
    inflation_s, settle_s : float (s), defaults 0.02, 0.01
    inflation_alpha_per_s : float (1/s), default 150
    sidewall_alpha_per_s : float (1/s), optional (default Table 3-5 at ``pressure_Pa``)
    max_s : float (s), default 0.3 (longest displacement-controlled loading)
    baseline_s : float (s), default 0.005 (rest before the drive: zero of the ground force)
    relaxation_alpha_per_s : float (1/s), optional
        Displacement control only: mass-proportional damping on every node from the end of
        the press through the hold (dynamic relaxation, :meth:`GroundSession.relax`), so that
        the held force is the static one; switched back to the sidewall damping before a
        release. None (default): the sidewall damping only.
    """

    pressure_Pa: float = 193e3
    load_N: float = 5895.0
    lateral_force_N: float = 1500.0
    ramp_s: float = 0.03
    hold_s: float = 0.10
    release_s: float = 0.15
    friction_1: float = 0.8
    target_dt_s: float | None = None
    threads: int | None = None
    output_interval_s: float = 5e-4
    control: str = "force"
    speed_m_per_s: float = 0.05
    blend_s: float = 0.005
    press_speed_m_per_s: float = 0.25
    inflation_s: float = 0.02
    settle_s: float = 0.01
    inflation_alpha_per_s: float = 150.0
    sidewall_alpha_per_s: float | None = None
    max_s: float = 0.3
    baseline_s: float = 0.005
    relaxation_alpha_per_s: float | None = None

    AXIS = 1
    KIND = "lateral_step_release"
    SYMBOL = "k_l"
    FORCE_FIELD = "lateral_force_N"
    DISP_COLUMN = "y_m"

    def __post_init__(self) -> None:
        _check_positive(self, ("pressure_Pa", "load_N", "lateral_force_N", "ramp_s", "hold_s",
                               "output_interval_s", "speed_m_per_s", "blend_s",
                               "press_speed_m_per_s", "inflation_s", "max_s"))
        if not (math.isfinite(self.release_s) and self.release_s >= 0):
            raise ValueError(f"LateralStiffnessRig.release_s must be >= 0 (s), "
                             f"got {self.release_s!r}")
        if self.control not in ("force", "displacement"):
            raise ValueError(f"LateralStiffnessRig.control must be 'force' or 'displacement', "
                             f"got {self.control!r}")
        _check_relaxation(self)

    def run(self, tire: TireFEModel) -> dict:
        """Run the test on ``tire``; return ``{"record", "k_l_N_per_m", "run", "history"}``."""
        if self.control == "displacement":
            return tangential_result(self, tire)
        sess = pressed_session(self, tire)
        sess.to_load_control(self.load_N)
        s = sess.solver
        s.body.fixed[1] = False
        t0 = s.t
        ramp = smooth_ramp(self.lateral_force_N, self.ramp_s, t_start_s=t0)
        t_rel = t0 + self.ramp_s + self.hold_s
        y0 = float(s.body_centre()[1])

        def lateral(t):
            return np.array([0.0, ramp(t) if t < t_rel else 0.0, 0.0, 0.0, 0.0, 0.0])

        sess.load_fn = lateral
        probes = {"force_N": lambda sv: float(lateral(sv.t)[1]),
                  "y_m": lambda sv: float(sv.body_centre()[1]) - y0,
                  "ground_fz_N": lambda sv: float(sess.ground_force()[2]),
                  "ground_fy_N": lambda sv: float(sess.ground_force()[1])}
        res = s.run(t_rel + self.release_s, output_interval_s=self.output_interval_s,
                    probes=probes)
        sess.runs.append(res)
        h = res.history
        hold_end = (h["t_s"] > t_rel - 0.2 * self.hold_s) & (h["t_s"] < t_rel)
        y_hold = steady_hold(h["t_s"], h["y_m"], t_rel - 0.5 * self.hold_s, t_rel)
        k_l = self.lateral_force_N / y_hold if y_hold != 0 else float("nan")
        cols = {"t_s": h["t_s"], "force_N": h["force_N"], "y_m": h["y_m"],
                "ground_fz_N": h["ground_fz_N"], "ground_fy_N": h["ground_fy_N"]}
        rig = {k: v for k, v in asdict(self).items()
               if v is not None and k not in ("threads", "speed_m_per_s", "blend_s", "max_s",
                                              "baseline_s")}
        rig["mass_kg"] = float(s.body_mass)
        rig["sidewall_alpha_per_s"] = sess.alpha_sw
        rig["mesh"] = asdict(tire.mesh.resolution)
        run = {"dt_s": s.dt, "steps": sum(r.steps for r in sess.runs),
               "wall_s": sum(r.wall_s for r in sess.runs),
               "energy_balance_error_1": sess.energy_balance_error(),
               "reached_load": sess.reached_load, "mass_scaling": s.mass_scaling,
               "threads": s.threads, "y_hold_m": y_hold,
               "ground_fz_hold_N": float(h["ground_fz_N"][hold_end].mean())}
        record = _make_record("lateral_step_release", cols,
                              {"load_N": self.load_N, "pressure_Pa": self.pressure_Pa,
                               "speed_m_per_s": 0.0}, _jsonable(rig),
                              {"force_N": "lateral force applied to the rim",
                               "y_m": "rim lateral displacement",
                               "ground_fz_N": "vertical ground force",
                               "ground_fy_N": "lateral ground force"}, run)
        return {"record": record, "k_l_N_per_m": k_l, "run": run, "history": h}


def lateral_compliance_split(rig: LateralStiffnessRig, tire: TireFEModel) -> dict:
    """Where the lateral rim-to-ground displacement of the displacement-controlled lateral
    test comes from: the same stages as ``rig`` (``control`` is ignored: displacement
    control, no release), then, at the end of the hold, the lateral displacements since the
    start of the drive (m) of

    * the rim (``rim_m``),
    * the carcass under the contact (``carcass_m``: crown-ply membrane nodes, part 7, within
      the contact arc),
    * the tread surface in contact (``surface_m``: the contact nodes; against a fixed ground
      this is the slip, elastic (penalty) and sliding),

    so that ``rim - carcass`` is the sidewall's share (ring translation and tilt relative to
    the rim: ``k_by`` and ``k_bgamma`` in series), ``carcass - surface`` the tread's (tread
    base and lugs in shear and bending), ``surface`` the contact's. Returns these with the
    held force ``force_N``, ``k_l_N_per_m`` = force / rim displacement and the share
    stiffnesses ``k_sidewall_N_per_m``, ``k_tread_N_per_m``, ``k_contact_N_per_m`` (force
    over each share: their compliances add up to ``1 / k_l``), the contact half-angle and
    the fraction of contact nodes at the Coulomb limit (``sliding_fraction_1``).
    """
    sess = pressed_session(rig, tire, relax=True)
    s = sess.solver
    x0 = s.x.copy()
    res, t_stop = sess.drive(1, rig.lateral_force_N, rig.speed_m_per_s, blend_s=rig.blend_s,
                             hold_s=rig.hold_s, max_s=rig.max_s, baseline_s=rig.baseline_s,
                             output_interval_s=rig.output_interval_s)
    if t_stop is None:
        raise RuntimeError(f"lateral_compliance_split: the ground's lateral reaction did not "
                           f"reach {rig.lateral_force_N} N within max_s = {rig.max_s} s")
    h = res.history
    t_end = t_stop + rig.hold_s
    force = steady_hold(h["t_s"], h["force_N"], t_stop, t_end)
    plane = sess.plane
    touching = plane.gap < 0
    # rotations held: the rim translates
    shares = series_shares(sess, 1, s.x[:, 1] - x0[:, 1], force)
    fn = -plane.penalty.k_n[touching] * plane.gap[touching]
    ft = np.linalg.norm(plane.ft[touching], axis=1)
    rim = shares["rim_m"]
    return {"force_N": force, **shares,
            "k_l_N_per_m": force / rim if rim != 0 else float("inf"),
            "contact_nodes": int(touching.sum()),
            "sliding_fraction_1": float(np.mean(ft >= 0.99 * plane.mu * fn)),
            "energy_balance_error_1": sess.energy_balance_error(),
            "ground_fz_N": float(sess.ground_force()[2])}
