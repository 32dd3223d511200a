"""Longitudinal tread stiffness on rigid ground (Sharifi 2020, Sec. 3.3.1 and 3.3.3, Fig. 3-11).

The study inflates the tire to 193 kPa, loads it with 5898 N, applies 1500 N longitudinally at
the wheel centre, holds until the longitudinal displacement is steady and releases; its
``k_cx`` (300 N/mm simulated, 302 N/mm measured) is the force over that steady displacement
(Fig. 3-11 plots displacement against time; Eq. 3-5..3-7, the slip-based route, cannot give
N/mm from a non-rolling test and is not what the figure shows). The wheel does not spin
(Fig. 3-12: "the rim is constrained").

Procedure here (times in s, defaults in brackets):

1. Inflate with the rim held (``inflation_s`` [0.02] ramp, ``settle_s`` [0.01], extra damping
   ``inflation_alpha_per_s`` [150 1/s] on all nodes), place the ground ``gap_m`` [0.5 mm]
   under the tread, put the study's sidewall damping in place (Table 3-5).
2. Press the rim down at ``press_speed_m_per_s`` [0.25 m/s] until the ground force reaches
   ``load_N`` [5898 N] (:func:`fe_backend.rigs._ground.press_until_load`); the rim then stays
   at that height (the ground force is recorded, ``ground_fz_N``: within 1 % of the load on
   ``coarse``, 8 % low on ``standard`` over the hold, see below).
3. Baseline: the rim is held for 5 ms; the mean longitudinal ground force (the inclined lugs
   leave some on the pressed tire) is the zero of the applied force.
4. Displacement control: the rim (all rotations held: no spin) moves along +x at a speed rising
   smoothly over ``blend_s`` [5 ms] to ``speed_m_per_s`` [0.1 m/s] until the ground's
   longitudinal reaction reaches ``longitudinal_force_N`` [1500 N]; the rim is then held for
   ``hold_s`` [0.02]. In a quasi-static test the force-controlled and displacement-controlled
   paths cross the same static force-displacement curve, so the steady displacement under the
   study's 1500 N is the held displacement here; the held rim does not ring at the 12 Hz
   wheel-on-tire mode the way a force-loaded free rim does, so a short hold is steady.
5. Release [``release_s`` 0.1]: the longitudinal dof is freed with no load and the wheel
   oscillates back (0 skips it).

``k_cx`` = steady hold force (MSER mean, :func:`identify.procedures.steady_mean`) over the held
displacement. The record (kind ``longitudinal_stiffness``) carries ``t_s``, ``x_m``
(rim-to-ground displacement), ``force_N`` (applied through the rim, measured at the ground plate),
``ground_fz_N``; the rig's ``mass_kg`` is the wheel mass that oscillates after the release.
The slope of force on displacement over 20-100 % of the force (``identify.slopes.ols_line``)
is reported as ``k_cx_slope_N_per_m``. The energy balance of every stage is checked by the
solver (``energy_balance_error_1``).

Mesh convergence (issue #4; :func:`tangential_compliance_split`, ``examples/fe_convergence.py
--kcx``; 193 kPa, 5898 N, 1500 N, 10 us mass scaling (+105 % mass on both meshes), 1 thread,
measured 13 Dec 2026 on a loaded machine). ``k_cx`` is NOT mesh-converged:

=====================  ==========  ==========  ===========  ===========
figure                 coarse       standard    coarse       standard
                       lugs         lugs        tread        tread
=====================  ==========  ==========  ===========  ===========
k_cx (N/mm)            199.7        124.1       248.7        148.6
sidewall share (N/mm)  1601         1182        1758         1312
tread share (N/mm)     234          149         296          176
contact share (N/mm)   9134         1939        12765        3498
ground fz, hold (N)    5885         5444        5947         5550
contact nodes / lugs   19 / 7       30 / 5      19 / 7       28 / 5
=====================  ==========  ==========  ===========  ===========

(shares: force over the rim-to-carcass, carcass-to-tread-surface and surface-to-ground
displacements; their compliances add up to ``1 / k_cx``; "lugs" counts face-connected lug
blocks touching the ground.) What it is not: the hexahedron rule (one-point or selective under
tread: -38 % and -40 %), mass scaling (same added fraction), friction sliding (no node at the
Coulomb limit on either mesh at the end of the hold; the contact share is 6 % of the
compliance on ``standard``). Part of it is the rig: with the rim height fixed where the press
first saw 5898 N, the ground force rises after the stop (6216 / 6083 N at the drive start)
and falls while the rim is driven and the lugs lean (5885 / 5444 N over the hold, -0.2 /
-7.7 %). A servo on the rim height (speed ``-(L - F_avg) / (k tau)``, tau 10 ms, force
averaged over 2 ms) settled within 1 % but went unstable while driving on ``coarse`` (the
ground force swung 0-27 kN): not shipped; a force-held rim needs a slower or damped loop. Most
of it is the tread share (x1.57)
and it follows the lug discretisation, which changes in kind between the presets: the lug
cells are the tread cells whose centres fall inside each lug's 139 x 25 mm parallelogram
(34 deg), so a ``coarse`` lug is two 1 x 2-cell blocks (27.6 mm along x, 68 mm across, not
inclined) joined along one edge, a ``standard`` lug a face-connected four-row staircase of
13.7 x 20 mm cells (2 cells thick along x), with 12 % less lug area (meshed 0.1466 / 0.1283 /
0.1377 m2 on coarse / standard / fine against 0.1460 printed). ``coarse`` is therefore not a
coarser model of the same lugs, and a calibration of ``k_cx`` on ``coarse`` does not carry to
the finer meshes; the fix belongs in the mesh (lugs meshed on their true footprint at every
resolution).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from ..tire.model import TireFEModel
from ._ground import join_histories, pressed_session, steady_hold
from .vertical import _jsonable, _make_record

__all__ = ["LongitudinalStiffnessRig", "tangential_result"]


@dataclass
class LongitudinalStiffnessRig:
    """Longitudinal tread stiffness test on rigid ground (rim not spinning).

    Parameters
    ----------
    pressure_Pa : float (Pa), default 193e3
    load_N : float (N), default 5898 (the study's validation load)
    longitudinal_force_N : float (N), default 1500
    speed_m_per_s : float (m/s), default 0.1
        Longitudinal rim speed while loading (negative: towards -x; force and displacement
        are then counted positive towards -x).
    blend_s, hold_s, release_s : float (s), defaults 0.005, 0.02, 0.1
    press_speed_m_per_s : float (m/s), default 0.25
    inflation_s, settle_s : float (s), defaults 0.02, 0.01
    inflation_alpha_per_s : float (1/s), default 150
    sidewall_alpha_per_s : float (1/s), optional (default Table 3-5 at ``pressure_Pa``)
    friction_1 : float (1), default 0.8
    max_s : float (s), default 0.3
        Longest loading stage before giving up (``reached_force`` false).
    target_dt_s : float (s), optional (mass scaling, reported)
    output_interval_s : float (s), default 5e-4
    threads : int, optional
    baseline_s : float (s), default 0.005
        Rest before the drive over which the ground force's zero is taken.
    relaxation_alpha_per_s : float (1/s), optional
        Displacement control only: mass-proportional damping on every node from the end of
        the press through the hold (dynamic relaxation, :meth:`GroundSession.relax`), so that
        the held force is the static one; switched back to the sidewall damping before a
        release. None (default): the sidewall damping only.
    """

    pressure_Pa: float = 193e3
    load_N: float = 5898.0
    longitudinal_force_N: float = 1500.0
    speed_m_per_s: float = 0.1
    blend_s: float = 0.005
    hold_s: float = 0.02
    release_s: float = 0.1
    press_speed_m_per_s: float = 0.25
    inflation_s: float = 0.02
    settle_s: float = 0.01
    inflation_alpha_per_s: float = 150.0
    sidewall_alpha_per_s: float | None = None
    friction_1: float = 0.8
    max_s: float = 0.3
    target_dt_s: float | None = None
    output_interval_s: float = 5e-4
    threads: int | None = None
    baseline_s: float = 0.005
    relaxation_alpha_per_s: float | None = None

    AXIS = 0
    KIND = "longitudinal_stiffness"
    SYMBOL = "k_cx"
    FORCE_FIELD = "longitudinal_force_N"
    DISP_COLUMN = "x_m"

    def __post_init__(self) -> None:
        _check_positive(self, ("pressure_Pa", "load_N", self.FORCE_FIELD, "blend_s", "hold_s", "press_speed_m_per_s", "inflation_s",
                               "max_s", "output_interval_s"))
        if not (math.isfinite(self.release_s) and self.release_s >= 0):
            raise ValueError(f"{type(self).__name__}.release_s must be >= 0 (s), "
                             f"got {self.release_s!r}")
        _check_relaxation(self)
        if not (math.isfinite(self.speed_m_per_s) and self.speed_m_per_s != 0):
            raise ValueError(f"{type(self).__name__}.speed_m_per_s must be a non-zero number "
                             f"(m/s; negative drives towards -x), got {self.speed_m_per_s!r}")

    def run(self, tire: TireFEModel) -> dict:
        """Run the test on ``tire``; return ``{"record", "k_cx_N_per_m", "run", "history"}``."""
        return tangential_result(self, tire)


def _check_positive(rig, names) -> None:
    for name in names:
        v = getattr(rig, name)
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{type(rig).__name__}.{name} must be a positive number, got {v!r}")


def series_shares(sess, axis: int, d, force_N: float) -> dict:
    """Where a tangential rim-to-ground displacement comes from, at the end of a hold:
    ``d`` (n_nodes,) node displacements along ``axis`` since the start of the drive (m,
    positive along the drive), ``force_N`` the held force. Returns the mean displacements of
    the rim (``rim_m``: the bead nodes), of the crown-ply nodes (part 7) inside the contact
    arc (``carcass_m``) and of the tread surface nodes in contact (``surface_m``), and the
    series stiffnesses ``k_sidewall_N_per_m`` (rim to carcass: the ring's translation and
    rotation on the sidewall), ``k_tread_N_per_m`` (carcass to contact surface: tread base
    and lugs) and ``k_contact_N_per_m`` (the contact's own slip), whose compliances add up to
    that of ``force / rim``; with the contact half-angle (deg)."""
    import numpy as np

    mesh, plane = sess.tire.mesh, sess.plane
    contact = plane.nodes[plane.gap < 0]
    theta = np.arctan2(mesh.X[:, 0], -mesh.X[:, 2])
    half = float(np.abs(theta[contact]).max()) if len(contact) else 0.0
    plies = np.unique(mesh.tri_conn[mesh.tri_part == 7])
    under = plies[np.abs(theta[plies]) <= half]
    rim = float(d[mesh.bead_nodes].mean())
    carcass = float(d[under].mean()) if len(under) else float("nan")
    surface = float(d[contact].mean()) if len(contact) else float("nan")

    def k(dd):
        return force_N / dd if dd != 0 else float("inf")

    return {"rim_m": rim, "carcass_m": carcass, "surface_m": surface,
            "k_sidewall_N_per_m": k(rim - carcass), "k_tread_N_per_m": k(carcass - surface),
            "k_contact_N_per_m": k(surface), "contact_half_angle_deg": math.degrees(half)}


def _check_relaxation(rig) -> None:
    a = rig.relaxation_alpha_per_s
    if a is None:
        return
    if not (isinstance(a, (int, float)) and math.isfinite(a) and a > 0):
        raise ValueError(f"{type(rig).__name__}.relaxation_alpha_per_s must be None or a "
                         f"positive number (1/s), got {a!r}")
    if getattr(rig, "control", "displacement") != "displacement":
        raise ValueError(f"{type(rig).__name__}.relaxation_alpha_per_s damps a quasi-static "
                         f"measurement: it needs control='displacement', got "
                         f"{rig.control!r}")


def tangential_result(rig, tire: TireFEModel) -> dict:
    """Shared body of the displacement-controlled tangential rigs (longitudinal, and the
    lateral rig with ``control="displacement"``): inflate, press, drive along ``rig.AXIS`` to
    the force, hold, release; the stiffness is the steady hold force over the held
    displacement."""
    force_target = float(getattr(rig, rig.FORCE_FIELD))
    sess = pressed_session(rig, tire, relax=True)
    s = sess.solver
    x0 = sess.rim_position(rig.AXIS)
    nodes0 = s.x[:, rig.AXIS].copy()
    load_run, t_stop = sess.drive(rig.AXIS, force_target, rig.speed_m_per_s,
                                  blend_s=rig.blend_s, hold_s=rig.hold_s, max_s=rig.max_s,
                                  baseline_s=rig.baseline_s,
                                  output_interval_s=rig.output_interval_s)
    sign = 1.0 if rig.speed_m_per_s > 0 else -1.0
    d_hold = sign * (s.x[:, rig.AXIS] - nodes0)  # at the end of the hold
    runs = [load_run]
    if rig.release_s > 0 and t_stop is not None:
        sess.unrelax()
        runs.append(sess.release(rig.AXIS, rig.release_s, x0_m=x0, sign=sign,
                                 output_interval_s=rig.output_interval_s))
    h = join_histories(*runs)
    reached = t_stop is not None
    k = k_slope = float("nan")
    x_hold = f_hold = fz_hold = float("nan")
    shares = None
    if reached:
        t_end = t_stop + rig.hold_s
        x_hold = steady_hold(h["t_s"], h["displacement_m"], t_stop, t_end)
        f_hold = steady_hold(h["t_s"], h["force_N"], t_stop, t_end)
        fz_hold = steady_hold(h["t_s"], h["ground_fz_N"], t_stop, t_end)
        k = f_hold / x_hold if x_hold > 0 else float("nan")
        shares = series_shares(sess, rig.AXIS, d_hold, f_hold)
        from identify.slopes import ols_line

        up = (h["t_s"] <= t_stop + 1e-12) & (h["force_N"] >= 0.2 * force_target)
        if up.sum() >= 3:
            k_slope = float(ols_line(h["displacement_m"][up], h["force_N"][up])[0])
    sym = rig.SYMBOL
    cols = {"t_s": h["t_s"], rig.DISP_COLUMN: h["displacement_m"], "force_N": h["force_N"],
            "ground_fz_N": h["ground_fz_N"]}
    settings = {k_: v for k_, v in asdict(rig).items() if v is not None and k_ != "threads"}
    settings["mass_kg"] = float(s.body_mass)
    settings["sidewall_alpha_per_s"] = sess.alpha_sw
    settings["mesh"] = asdict(tire.mesh.resolution)
    settings["axis"] = "xyz"[rig.AXIS]
    run = {"dt_s": s.dt, "steps": sum(r.steps for r in sess.runs),
           "wall_s": sum(r.wall_s for r in sess.runs),
           "energy_balance_error_1": sess.energy_balance_error(),
           "reached_load": sess.reached_load, "reached_force": reached,
           "mass_scaling": s.mass_scaling, "threads": s.threads,
           "displacement_hold_m": x_hold, "force_hold_N": f_hold,
           "ground_fz_hold_N": fz_hold, "force_baseline_N": sess.drive_baseline_N,
           f"{sym}_N_per_m": k,
           f"{sym}_slope_N_per_m": k_slope,
           "t_stop_s": t_stop if reached else None,
           "series_shares": shares}
    record = _make_record(rig.KIND, cols,
                          {"load_N": rig.load_N, "pressure_Pa": rig.pressure_Pa,
                           "speed_m_per_s": 0.0}, _jsonable(settings),
                          {rig.DISP_COLUMN: f"rim-to-ground displacement along "
                                             f"{'xyz'[rig.AXIS]}",
                           "force_N": "force applied to the tire through the rim along the "
                                      "axis (minus the ground's reaction); 0 after release",
                           "ground_fz_N": "vertical ground force"}, run)
    return {"record": record, f"{sym}_N_per_m": k, f"{sym}_slope_N_per_m": k_slope,
            "run": run, "history": h}


def tangential_compliance_split(rig, tire: TireFEModel) -> dict:
    """Where the rim-to-ground displacement of a displacement-controlled tangential test
    (``rig``: :class:`LongitudinalStiffnessRig`, or the lateral rig, along ``rig.AXIS``)
    comes from, and what the pressed contact looks like.

    Same stages as ``rig`` (no release). At the end of the hold, the displacements along the
    axis since the start of the drive (m) of the rim (``rim_m``), of the crown-ply nodes
    (part 7) inside the contact arc (``carcass_m``) and of the tread surface nodes in contact
    (``surface_m``: the contact's own share, split into the penalty's elastic stick
    ``|f_t| / k_t`` (``stick_m``) and the rest, friction sliding (``sliding_m``)). Their
    force ratios are the series shares: ``k_sidewall`` (rim to carcass: ring translation
    and rotation), ``k_tread`` (carcass to contact surface: tread base and lugs), ``k_contact``;
    their compliances add up to ``1 / k``.

    The pressed contact: vertical ground force when the press stopped
    (``fz_press_stop_N``), its mean over the baseline rest before the drive
    (``fz_baseline_N``) and over the hold (``fz_hold_N``), the nodes in contact and how many
    of them are lug nodes (``contact_nodes``, ``contact_lug_nodes``), the number of distinct
    lug blocks they belong to (``contact_lugs``: face-connected groups of lug hexahedra), the
    largest node's share of the vertical force and the fraction at the Coulomb limit at the
    end of the hold (``sliding_fraction_1``).
    """
    import numpy as np

    force_target = float(getattr(rig, rig.FORCE_FIELD))
    sess = pressed_session(rig, tire, relax=True)
    s, axis, plane, mesh = sess.solver, rig.AXIS, sess.plane, tire.mesh
    fz_stop = float(sess.ground_force()[2])
    x0 = s.x.copy()
    res, t_stop = sess.drive(axis, force_target, rig.speed_m_per_s, blend_s=rig.blend_s,
                             hold_s=rig.hold_s, max_s=rig.max_s, baseline_s=rig.baseline_s,
                             output_interval_s=rig.output_interval_s)
    if t_stop is None:
        raise RuntimeError(f"tangential_compliance_split: the ground's reaction did not reach "
                           f"{force_target} N within max_s = {rig.max_s} s")
    baseline = sess.runs[-2]
    h = res.history
    t_end = t_stop + rig.hold_s
    force = steady_hold(h["t_s"], h["force_N"], t_stop, t_end)
    fz_hold = steady_hold(h["t_s"], h["ground_fz_N"], t_stop, t_end)
    # the baseline run records only the tangential force: take fz from the drive's first
    # samples (the rim is still at rest there: the speed ramps up smoothly)
    sign = 1.0 if rig.speed_m_per_s > 0 else -1.0
    d = sign * (s.x[:, axis] - x0[:, axis])
    shares = series_shares(sess, axis, d, force)
    touching = plane.gap < 0
    contact = plane.nodes[touching]
    fn = np.maximum(-plane.penalty.k_n[touching] * plane.gap[touching], 0.0)
    ft = plane.ft[touching]
    ftn = np.linalg.norm(ft, axis=1)
    # the stick spring pulls a node back: f_t = -k_t (elastic tangential offset)
    stick = float(np.mean(-sign * ft[:, axis] / plane.penalty.k_t[touching]))
    lug_hex = mesh.hex_conn[mesh.hex_part == 1]
    lug_nodes = np.unique(lug_hex)
    in_lug = np.isin(contact, lug_nodes)
    n_lugs = _lug_blocks_touched(lug_hex, contact[in_lug])
    rim = shares["rim_m"]
    return {"force_N": force, **shares,
            "stick_m": stick, "sliding_m": shares["surface_m"] - stick,
            "k_N_per_m": force / rim if rim != 0 else float("inf"),
            "fz_press_stop_N": fz_stop,
            "fz_drive_start_N": float(h["ground_fz_N"][0]) if len(h["ground_fz_N"]) else
            float("nan"),
            "fz_hold_N": fz_hold, "force_baseline_N": sess.drive_baseline_N,
            "baseline_samples": int(len(baseline.history["t_s"])),
            "contact_nodes": int(len(contact)),
            "contact_lug_nodes": int(in_lug.sum()), "contact_lugs": n_lugs,
            "max_node_share_1": float(fn.max() / fn.sum()) if fn.sum() > 0 else float("nan"),
            "sliding_fraction_1": float(np.mean(ftn >= 0.99 * plane.mu * fn)),
            "energy_balance_error_1": sess.energy_balance_error(),
            "dt_s": s.dt, "mass_scaling": s.mass_scaling,
            "wall_s": sum(r.wall_s for r in sess.runs)}


def _lug_blocks_touched(lug_hex, nodes) -> int:
    """Number of face-connected groups of lug hexahedra (``lug_hex`` (n, 8) node indices)
    that own at least one of ``nodes``."""
    import numpy as np

    n = len(lug_hex)
    parent = np.arange(n)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    faces = lug_hex[:, [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
                        [3, 0, 4, 7]]].reshape(-1, 4)
    key = np.sort(faces, axis=1)
    owner = np.repeat(np.arange(n), 6)
    _, inv = np.unique(key, axis=0, return_inverse=True)
    inv = inv.ravel()
    first = {}
    for f, e in zip(inv, owner):
        if f in first:
            ra, rb = find(first[f]), find(e)
            if ra != rb:
                parent[ra] = rb
        else:
            first[f] = e
    touched = np.isin(lug_hex, nodes).any(axis=1)
    return int(len({find(e) for e in np.nonzero(touched)[0]}))
