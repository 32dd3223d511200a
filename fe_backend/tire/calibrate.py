"""Calibration of the FE tire to the measured stiffnesses of the HLFS 220/70B16 (issue #4).

Targets (``rigidring/data/hlfs/hlfs_tire_validation_measured.csv``, Sharifi 2020 Sec. 3.3):

* vertical ``k_tot`` = 250 N/mm, ramp load at 103 kPa (the figure text; the table of simulated
  values lists 422 N/mm for 193 kPa): the study's Eq. 6-1, ``k_tot = applied load / vertical
  deflection``, a secant through the origin (Sec. 6.2.1, Table 6-1 "using 6000 N ramp
  load"): the applied load ``vertical_load_N`` (6 kN) over the rim deflection at which the
  ground force first reaches it (:func:`secant_at_load`). The FE curve is progressive (it
  stiffens with deflection), so the slope over 20-100 % of the load (by
  :func:`identify.slopes.ols_line`, compared with the 250 N/mm until session 4) is far above
  the secant (coarse, printed cards: 321-329 against 251-259 N/mm) and the slope below 2 kN
  below it (181 N/mm); both are kept as named details (``k_tot_slope_N_per_m``,
  ``k_tot_below_2kN_N_per_m``). The study's Sec. 3.3 text also calls k_tot "the slope" of
  force on deflection, but of the measured curve, which it describes as nearly linear: for
  a linear curve slope and secant agree, for the FE's progressive one only Eq. 6-1 is the
  definition the 250 N/mm can be compared with;
* lateral ``k_l`` = 305 N/mm at 193 kPa, 5895 N, 400 N lateral (Eq. 3-4: force over steady
  lateral rim-to-ground displacement), :class:`fe_backend.rigs.LateralStiffnessRig` with
  ``control="displacement"``;
* longitudinal ``k_cx`` = 302 N/mm at 193 kPa, 5898 N, 1500 N longitudinal (force over steady
  rim-to-ground displacement, wheel not spinning), :class:`fe_backend.rigs.
  LongitudinalStiffnessRig`.

The hold values of the tangential rigs are MSER steady means (:func:`identify.procedures.
steady_mean`).

The rigs and their numerical settings are defined once, :class:`RigSettings` (mesh, lugs,
hexahedron rule, mass scaling, ramp load, rim speeds, hold, inflation phases) with
:func:`vertical_rig`, :func:`tangential_rig` (table :data:`TANGENTIAL_RIGS`: symbol -> rig
class, speed field, further arguments) and :func:`vertical_result`; the validation runner
(:mod:`fe_backend.validation`, ``ValidationSettings.rigs``) runs the same rigs with the same
settings, so a calibrated set validates to the numbers it was fitted to.

Why the validation runner and this module once disagreed (k_l 152.4 against 173.8 N/mm on
the same coarse tire, session 3): not a rig setting. Both ran 400 N lateral at 5895 N and
193 kPa (the Sec. 3.3 validation test, the one measured at 305 N/mm; Sec. 6.3's 1.5 kN is
the step-release test of the rigid-ring tables), displacement control, one-point lugs, 10 us
mass scaling, the same speeds and holds: :func:`evaluate` with no adjustment gives
152433.9 N/m, the runner's value to the digit. The calibration's start point held the
carcass cords at a 35 deg crown angle (a balanced +-55 deg pair from the meridian) while the
runner's printed cards keep the printed 0/90 deg layers, which carry no in-plane shear: that
is the 14 %. For the measured test the physically right choices are the 400 N load,
quasi-static displacement control (same static curve as the study's force control, without
the free rim's ringing), selectively integrated lugs (one-point lugs fold in shear) and a
bias-ply crown angle (no bias-ply carcass has 0/90 deg cords); the calibration therefore
holds the crown angle at 35 deg (:data:`DEFAULT_FIXED`) and the calibrated set carries it.

Procedure (:func:`calibrate`): a few card adjustments ``p`` (default: the carcass stack
thickness factor, the under-tread modulus factor, the tread compound modulus factor:
:data:`DEFAULT_PARAMETERS`; all names in :data:`fe_backend.tire.materials.CARD_PARAMETERS`)
are varied in the coordinates ``u`` (an angle in units of 10 deg, the scales as natural
logarithms) within :data:`PARAMETER_BOUNDS`, and the residuals are the log ratios ``r_i =
ln(k_i / k_i,measured)`` (relative errors, scale-free). Each evaluation runs the three rigs
on the chosen mesh with the measured-condition settings (mass scaling to ``target_dt_s``,
reported; short holds; no release phase: only the static stiffness is needed). The Jacobian is taken by forward differences (step
``fd_step``), then the damped Gauss-Newton (Levenberg-Marquardt) step ``du`` minimising ``|J du + r|^2 +
lambda |D du|^2`` (``D^2 = diag(J^T J)``) inside the parameter bounds and the box ``|du_i| <=
max_step`` (bounded linear least squares) is taken if it lowers ``|r|``; otherwise ``lambda`` grows tenfold and the Jacobian is differentiated afresh. After an
accepted step the Jacobian is refreshed by Broyden's rank-one update (one evaluation per
iteration). With ``jacobian_settings`` (e.g. a coarser mesh) the forward differences are
taken on that cheaper model and only the step-deciding residuals on the calibration mesh
(two-fidelity Gauss-Newton; Broyden's update corrects the borrowed sensitivities). The
iteration stops when every ``|k_i / k_i,measured - 1|`` is below
``tolerance`` (default 5 %, half the 10 % acceptance) or after ``max_evaluations``; the best
point seen is returned.

Every evaluation is stored on disk (``cache_dir``, one JSON file per evaluation keyed by a
hash of the adjustments, the mesh, the rig settings and the targets), so an interrupted
calibration resumes where it stopped: the iteration is deterministic and re-runs only the
evaluations it has not stored.

Status on the ``coarse`` mesh (measured 13 Dec 2026, mass scaling to 10 us, one thread on a
heavily loaded machine, about 30 min per evaluation): the default parameters cannot reach the
targets, and no calibrated set is shipped yet (``hlfs_tire(material_set="calibrated")`` says
so). Start point (crown 35 deg, printed moduli): k_tot 241.2 N/mm at 103 kPa (identify's
automatic window 199.1, secant 205.3), k_l 138.0 N/mm (printed 0/90 cords: 117), k_cx not
measurable: the locked wheel's longitudinal ground force does not grow with rim travel (about
-40 N/mm with the printed cards, the same in both directions; 1500 N is not reached in 30
mm). Forward differences: crown 35 -> 38 deg: k_tot -0.8 %, k_l 0.0 %; cord modulus x1.35:
k_tot +2.3 %, k_l +7.3 %; tread rubber x1.35: k_tot +6.1 %, k_l +6.8 %. Probes (crown 35 deg):
tread rubber x4: k_l 197 N/mm, longitudinal force 467 N at 5 mm; hourglass coefficient 0.25
instead of 0.05: k_l 138, 483 N at 5 mm; the same tire without lugs: k_l 190 N/mm, k_cx 558
N/mm. Finer meshes (crown 35 deg, printed moduli) do not change this: ``standard``: k_l 128
N/mm, longitudinal force 456 N at 5 mm; ``coarse`` with 168 divisions around: k_l 122 N/mm,
311 N at 5 mm. Longitudinal, coarse, crown 35 deg: -40 N/mm at 5898 N and -22 N/mm at 2000 N
(force at 5 mm over 5 mm); tread rubber x4 or hourglass 0.25: about +95 N/mm; no lugs: 558
N/mm. The load dependence (about -4.6 N/mm per kN: the -P/h softening of a loaded tire moved
at fixed height, h about 0.2 m) leaves an elastic longitudinal stiffness near zero at zero
load with lugs, and raising the lugs' hourglass stiffness (directly, or through their
modulus) restores some of it: the one-point lug hexahedra have a nearly zero-energy
(hourglass) mechanism in longitudinal shear, and k_l stays short of 305 N/mm even without
lugs. The card calibration cannot close until the lug elements are fixed (fully or
selectively integrated hexahedra, or stiffer hourglass control); the machinery is tested on a
closed-form model.

Status after the lateral study (session 3, 13 Dec 2026, coarse, 10 us, one thread, loaded
machine; the diagnosis is in :mod:`fe_backend.rigs.lateral`): the geometry now has the
7.00 in rim and the lower sidewall tied to a 25 mm rim flange. Printed cards, crown 35 deg:
k_tot 248.9 N/mm at 103 kPa (-0.4 %: met), k_l 173.8 N/mm (-43 %; 138.0 before). The
longitudinal target is left out (``symbols=("k_tot", "k_l")``, ``--symbols k_tot,k_l``)
until the lug hexahedra carry 1500 N. Forward differences at the printed start
(``rigidring fe calibrate --symbols k_tot,k_l --parameters carcass_cord_modulus_scale,
tread_rubber_modulus_scale --fixed carcass_crown_angle_deg=35``): cord modulus x1.35: k_tot
+2.5 %, k_l +3.8 %; tread rubber x1.35: k_tot +6.6 %, k_l +4.7 %. The Gauss-Newton step
that meets both targets on this Jacobian is a cord modulus x5900 with the tread rubber
x0.04. Near the targets (parent-sheet modulus x2, tread rubber x1.5: k_tot 297.0, k_l
224.4 N/mm): parent modulus x1.35: k_tot +8.7 %, k_l +0.6 %; tread rubber x1.35: k_tot
+8.3 %, k_l +4.0 %. Every card adjustment raises k_tot about as fast as k_l or faster, and
the tire's lateral compliance is split between the sidewall and the tread on its soft
under-tread card (287 and 418 N/mm with selectively reduced tread hexahedra,
``integration="tread"``: k_l 169.1): the lateral target is not
reachable by card adjustments with the vertical one held, and no calibrated set is shipped.

Status, session 4 (13 Dec 2026, coarse, 10 us mass scaling, selectively integrated lugs,
crown 35 deg, one thread on a machine at load 8-10; ``rigidring fe calibrate --cache-dir DIR
--max-step 1.5 --jacobian-mesh 48,12,2,2 --max-evaluations 9``). Start (printed cards):
k_tot 329.3 N/mm at 103 kPa (+32 %; secant 258.6, identify 370.7; the selective lugs carry
their bonded compression and bending, the one-point lugs' 248.9 was their hourglass
softness), k_l 160.5 (-47 %), k_cx 209.9 (-30 %); 106 % added mass. Jacobian d ln k / d ln p
(48 x 12 x 2 x 2 mesh, steps x1.35): carcass thickness k_tot 0.27, k_l 0.47, k_cx 0.06;
under-tread modulus 0.15, 0.12, 0.28; tread modulus 0.30, -0.09, 0.62. Every parameter
raises k_tot, which must fall by 24 % while k_l rises by 90 % and k_cx by 44 %: the exact
solution on this Jacobian is thickness x0.09, under tread x69000, tread x0.014; inside the
bounds the least-squares optimum of the linear model leaves +48 / -18 / -20 % and the minimax
optimum +35 / -26 / -26 %. Measured on coarse: thickness x1.467, under tread x4.48, tread
x0.591: k_tot 360.6 (+44 %), k_l 191.4 (-37 %), k_cx 226.8 (-25 %) (accepted, |r| 0.66 from
0.79); thickness x2.36, under tread x13 (its bound: the tread card's modulus), tread x0.391:
k_tot 405.6 (+62 %), k_l 236.3 (-23 %), k_cx 203.4 (-33 %) (rejected). The three targets
cannot be met at once with these cards: the model's ratios k_tot / k_l = 2.05 and k_tot /
k_cx = 1.57 (measured 0.82 and 0.83) are set by its structure, not by moduli that scale all
three together. No calibrated set is shipped.

Status, session 5 (13 Dec 2026, the same settings, k_tot now by Eq. 6-1). The definition of
k_tot decided the vertical: the shipped model gives 254.9 N/mm (+2.0 %; deflection 23.5 mm at
6 kN; slope 175.9 below 2 kN, 329.3 over 20-100 %: a progressive curve), k_l 160.5 (-47 %),
k_cx 209.9 (-30 %). The structural study (:mod:`fe_backend.rigs.lateral`,
``examples/fe_lateral_structure.py``, one assumption at a time) found the under-tread card
(printed shear modulus 0.47 MPa) the one change that moves both lateral shares: as stiff as
the tread card (x13.2) 341.5 / 272.5 / 356.5 N/mm, k_l's sidewall and tread shares x1.6 and
x1.9; the 50 mm flange tie raises the sidewall share alone (262.9 / 182.8 / 219.2). Together
with the tread compound x0.6 (G 3.8 MPa): 314.0 / 320.4 / 298.9 (k_l +5 % and k_cx -1 %
met, k_tot +26 %; k_l's shares 811 and 548 N/mm). The crown rubber that gives back the
vertical also takes the lateral: tread compound (cards 1-3) x0.385 instead of x0.6: 273.6 /
187.6 / 197.0 (d ln k / d ln p here 0.31 / 1.21 / 0.94); the lugs alone (card 1,
``lug_rubber_modulus_scale``) x0.385 with the under tread and shoulder kept stiff: 318.2 /
296.5 / 228.5: softening the lugs does not lower k_tot, so the vertical compliance lost with
the stiff under tread sits in the crown band that also carries k_l. What is left is a lever
on the vertical alone (the flange tie and the rim width act on the lateral alone, the crown
rubber on both), and the coarse k_cx is not mesh-converged (``standard`` 124 N/mm). No
calibrated set is shipped.

Status, session 7 (14 Dec 2026, coarse, one thread on an idle core). The session 4-5 lateral
figures above were measured with 10 us mass scaling (106 % added mass on the shipped tire,
546 % with an 8 mm tread base) and a 15 ms hold: the heavy tire's slow lateral mode rang
through the hold (+-50 N around 420 N, the pressed tire bouncing +-150 N vertically) and the
MSER mean of a part-cycle gave k_l values that depended on the scaling (8 mm base, tread
x0.6: 354.0 N/mm at 10 us, 237.9 at 4 us, 248.9 at 2.5 us). The rig settings now use 4 us
(8 % added mass on the shipped tire), a 40 ms hold and dynamic relaxation of the tangential
rigs (``relaxation_alpha_per_s`` 300 1/s: the held force converges, shipped tire 482.9 N at
2.978 mm, k_l 162.2 N/mm, against 162.7 from a 60 ms mean of the ringing hold). Re-measured
(``examples/fe_lateral_structure.py``, N/mm, k_tot / k_l (sidewall, tread share) / k_cx):
shipped 253.7 / 162.3 (301, 357) / 215.9; under tread x13 351.1 / 195.2 (286, 666) / 387.8;
50 mm flange tie 262.8 / 182.3 (363, 370) / 219.9; carcass stack x2 303.2 / 187.3 (425, 337);
under tread x13 + 50 mm tie + tread x0.6 311.7 / 222.5 (389, 529); the same on an 8 mm tread
base 264.6 / 220.0 (352, 591) / 286.1 (the validation's structural extension). The session
5 probe's "k_l 320.4" was the ringing. The sidewall share is the limit: every variant keeps
it at 290-430 N/mm, while 305 N/mm in series with a 600 N/mm tread share needs about 620.
The membrane flank (no bending stiffness, as in the study) with its pressure stiffness and a
short bead tie cannot give that; the levers measured (tie height, carcass thickness, rim
width) add 10-40 % each and the carcass thickness raises k_tot as fast. The belt rigs (static, relaxed: ring translation and rotation on the
sidewall) place the deficit against the study's own FE tables at 193 kPa: k_by 594 kN/m
(study 1250), k_bgamma 121 kN m/rad (study 207), i.e. a contact-point sidewall share
``1 / (1 / k_by + R^2 / k_bgamma)`` of 318 N/mm against the study's 605 (R = 0.42 m); per
change: carcass stack x2 681 / 190, 50 mm tie 733 / 149, 8.00 in rim 659 / 126, card-7 cord
E and G exchanged 615 / 106, shape exponent 2.5 or 5 within 4 %. The carcass thickness is
the strongest lever on the flank but stiffens the crown band (k_tot +20 %), so the flank's
stack has its own factor, ``flank_carcass_thickness_scale`` (ply turn-ups, chafers and
fillers that a bias-ply flank carries and the crown does not), and the rim width is open
to the calibration (:data:`fe_backend.tire.model.DIMENSION_PARAMETERS`). Measured with the
structural extension (under tread x13 on an 8 mm base, 50 mm tie, tread x0.6): flank x2
279.3 / 273.1 (493, 616) / 294.5; flank x3 with the 8.00 in rim 295.7 / 302.4 (617, 594) /
288.0; the same with the under tread x6 268.3 / 264.9 (523, 539) / 241.9. A Levenberg-Marquardt
run from there (``--parameters tread_base_m,flank_carcass_thickness_scale,
tread_rubber_modulus_scale``, under tread x13, 50 mm tie and the 8.00 in rim fixed; 14
evaluations) found no better point: its Jacobian (d ln k / du; base, flank, tread) k_tot
0.178, 0.142, 0.264; k_l 0.106, 0.197, 0.397; k_cx 0.101, 0.025, 0.749 asks for a 3 mm
base, and at 6 mm k_l already falls 18 % (nonlinear). Levers on the vertical measured on
flank3_w8: sidewall rubber x0.5 295.1 / 299.1 / 288.1 (none); section shape exponent 2.5
276.3 / 263.5 / 195.9 (k_cx falls); under tread x6 268.3 / 264.9 / 241.9; card-6 parent
sheet x1/3 (printed 800 MPa) 253.5 / 258.0 / 269.0 (k_tot and k_l alike); crown angle 45
deg (the study's text: bias-ply crown angles "roughly around 50 degrees") 281.9 / 302.2 /
281.8: the vertical alone, -4.7 %. With the crown at 45 deg the parent sheet and the tread
compound trade the vertical against the longitudinal (linear estimate from the measured
sensitivities): parent x0.6, tread x0.66 263.5 / 289.5 / 293.9; parent x0.5, tread x0.69
262.3 / 294.4 / 298.6 (+4.9 / -3.5 / -1.1 %, all three within 5 %). That point is the
shipped calibrated set (``hlfs_calibrated.json``), written by ``rigidring fe calibrate
--parameters carcass_parent_modulus_scale,tread_rubber_modulus_scale,
flank_carcass_thickness_scale --start carcass_parent_modulus_scale=0.5 --start
tread_rubber_modulus_scale=0.69 --start flank_carcass_thickness_scale=3.0 --fixed
carcass_crown_angle_deg=45 --fixed under_tread_modulus_scale=13 --fixed tread_base_m=0.008
--fixed rim_flange_height_m=0.05 --fixed rim_width_m=0.2032 --write`` (converged at its
start: the search that found the start is the sequence above). The calibrated tire weighs
28.1 kg (printed 37.2 kg; the printed cards' tire 25.3 kg).

Status, session 8 (24 Dec 2026). Every figure of session 7 above was measured on the old
coarse grid, whose lugs (cells picked by their centres) were larger and stiffer than the
converged ones: the coarse tire was 18 % stiffer vertically than ``standard`` and k_cx
differed by 38 %. With the lugs meshed on their outline (``fe_backend.tire.mesh``, coarse
84 x 26, converged within 3 % against standard) the shipped set gives k_tot 268.6 (+7.5 %),
k_l 243.3 (-20.2 %), k_cx 282.7 N/mm (-6.4 %) on ``coarse`` and 259.8 / 233.7 / 288.4 on
``standard``: the lateral target is missed. Probes from the set on ``coarse`` (k_tot / k_l /
k_cx): crown 55 deg 265.0 / 240.6 / 278.7; crown 70 deg 263.7 / 220.8 / 274.3 (radial flank
cords lower k_l); lugs x0.7 253.2 / 219.7 / 237.0; sidewall rubber x10 277.7 / 251.6 / 288.0
and x30 283.4 / 254.0 / 291.6 (flank bending does not separate the lateral from the
vertical); flank carcass x4.5 (beyond its bound of 3) k_l 266.6 with the sidewall share 517
-> 660 N/mm and the tread share 488 -> 478. Log sensitivities (d ln k / d ln x) of the lugs
0.16 / 0.29 / 0.49, of the card-6 parent sheet 0.14 / 0.15 / 0.06: every bounded lever raises
k_l with k_tot, and a least-squares step onto all three needs the lugs x13 and the parent
sheet x0.03. The model's ratio k_l (193 kPa) / k_tot (103 kPa) is 0.91 against the measured
1.22, while its vertical curve is progressive (216 N/mm below 2 kN, 368 N/mm over 20-100 % of
the load at 193 kPa; secant 268.6 / 304.4 / 323.2 N/mm at 103 / 193 / 275 kPa) where the
study reports the measured curve linear. Open: what in the tire makes the measured vertical
linear and soft against a stiff lateral (tread-shoulder contact growth, pressure sensitivity
of the flank, the bead region).

Status, session 9 (24 Dec 2026, coarse, calibrated set, one thread per run; k_tot / k_l /
k_cx in N/mm, k_l's sidewall / tread shares from :func:`fe_backend.rigs.lateral.
lateral_compliance_split`). Contact friction 0.8 -> 3: k_l 243.3 -> 254.4 (sliding
fraction of the 19 contact nodes 0.16 -> 0): partial sliding costs 4 %. Card 7 with its
cord modulus and in-plane shear modulus exchanged (cords 600 MPa, shear 1 MPa, a suspected
column swap of the printed card): 307.3 / 220.4 / 305.8, sidewall share 517 -> 413: the
belt plies' printed 600 MPa shear is what carries the contact load around the crown ring;
that shear x3 and x10: k_l 243.3 and 241.1 (sidewall share 543 and 541), k_tot +3 %:
saturated. Card-6 cord modulus x3: 286.7 / 263.0 / 287.9 (sidewall share 612; d ln k / d ln
x 0.059 / 0.071 / 0.017). Pressure (lateral rig at 103 / 193 / 275 kPa): k_l 189.8 / 243.3 /
246.0 with sidewall shares 324 / 517 / 628 and tread shares 491 / 488 / 421; the study's FE
228 / 288 / 290 has the same saturating shape, 17-20 % higher. The flank share is nearly
proportional to the pressure (extrapolated to 0 kPa: about 100 N/mm, the study's belt
tables about 500 for k_by), the tread share (lugs and tread base) does not depend on it and
is the limit from 193 kPa on: 305 N/mm with the 517 N/mm flank needs a 740 N/mm tread
share. A squarer section (shape exponent 5 instead of 3.5): 256.0 / 233.4 / 317.3 (sidewall
share 459, tread 506); a 75 mm bead tie instead of 50 mm: 275.6 / 262.0 / 287.0 (sidewall
634, tread 484; d ln k / d ln h 0.064 / 0.183 / 0.037, the best-separating lever, as at 25
-> 50 mm). A linear solve on the measured sensitivities of the lugs, the flank stack and
the parent sheet asks for the flank x150 and the parent sheet x0.002, on the tie, the lugs
and the section shape for a tie x23: no bounded combination of the levers measured reaches
the three targets. The tread share is half a hand estimate for the 3.4 lugs in contact
fully gripped (along-lug shear 500 kN/m and across-lug bending 171 kN/m per lug: about 1060
N/mm laterally), with 16-20 contact nodes on ``coarse``.

Status, session 10 (24 Dec 2026; the calibration mesh ``84,26,3,3``: the coarse grid with
three hexahedron layers through the rubber and the lugs, :data:`fe_backend.validation.
CALIBRATION_MESH`; one thread per run; k_tot / k_l (sidewall, tread share) / k_cx in N/mm).
Two layers leave the lateral 9 % high (session 9), so the levers were re-measured on three:
session-9 set 271.9 / 221.1 (440, 481) / 272.2; lugs x1.5 288.1 / 233.2 (458, 518); under
tread x2 293.1 / 218.1 (448, 438) and x0.5 249.9 / 231.1 (513, 426) / 244.8; tread base 12
mm 299.6 / 213.8 (445, 417); bead tie 75 mm 277.8 / 250.4 (590, 471); flank stack x1.5
276.7 / 229.1 (481, 490); friction 3 (no node sliding): k_l 232.4. The tread share follows
the length of the contact more than the lugs' modulus (lugs x1.5: +8 %; a stiffer or
thicker crown band shortens the patch from 19 to 16 contact nodes and lowers it), and on
this mesh the bead tie is the strongest lateral lever (d ln k_l / d ln h 0.31 against 0.18
with two layers; d ln k_tot / d ln h 0.05). Softening the under tread lowers the vertical
(d ln k_tot / d ln x 0.12) and raises the flank share, the lugs give back the longitudinal.
Combinations (tie, under tread, lugs on top of the session-9 set): 75 mm, x0.5, x1.3 267.7
/ 270.7 (643, 501) / 283.6; 75 mm, x0.33, x1.5 259.8 / 265.0 / 271.6; 90 mm, x0.5, x1.3
274.6 / 291.4 (769, 501) / 286.7; 85 mm, x0.5, x1.4 271.5 / 285.7 / 294.7; 90 mm, x0.5,
x1.3 with a 7 mm tread base 268.8 / 285.2 (750, 488) / 293.2 (+7.5 / -6.5 / -2.9 %: all
three within 10 % at once); the same with the under tread x0.4 264.5 / 274.4 / 279.6. The
last but one is the shipped set, written by ``rigidring fe calibrate --mesh 84,26,3,3
--parameters rim_flange_height_m,under_tread_modulus_scale,lug_rubber_modulus_scale --start
rim_flange_height_m=0.09 --start under_tread_modulus_scale=6.5 --start
lug_rubber_modulus_scale=1.3 --fixed carcass_crown_angle_deg=45 --fixed tread_base_m=0.007
--fixed rim_width_m=0.2032 --fixed carcass_parent_modulus_scale=0.5 --fixed
tread_rubber_modulus_scale=0.69 --fixed flank_carcass_thickness_scale=3 --tolerance 0.10
--max-evaluations 1 --write`` (the search that found the start is the sequence above). What
it assumes: the lower sidewall held rigid up to 90 mm above the bead seat (58 % of the
section height; the tie stands in for the bead region's stiffness, which the membrane flank
without bending stiffness lacks), the lugs at 0.90 of the printed lug card, the under tread
at 4.5 times its printed card (G about 2.1 MPa instead of 0.47). Its figures on ``standard``
with three layers are in the README.

References
----------
Sharifi, M. (2020). Modelling and validation of agricultural tire-terrain interaction. MASc
thesis, Ontario Tech University, Sec. 3.3.
Nocedal, J., Wright, S. J. (2006). Numerical Optimization, 2nd ed., Sec. 10.3 (Levenberg-
Marquardt) and 11.1 (Broyden's update).
"""

from __future__ import annotations

import csv
import hashlib
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from identify.slopes import secant_at_load
from rigidring.errors import DataFileError

from .materials import CARD_PARAMETERS, hlfs_material_cards
from .model import DIMENSION_PARAMETERS, split_adjustments

#: every parameter a calibration may vary or hold: the card adjustments and the unprinted
#: dimensions (name -> (unit, meaning))
PARAMETERS = {**CARD_PARAMETERS, **DIMENSION_PARAMETERS}

__all__ = ["CalibrationError", "Target", "measured_targets", "RigSettings",
           "TANGENTIAL_RIGS", "tangential_rig", "vertical_rig", "secant_at_load",
           "vertical_result", "evaluate", "EvaluationCache", "calibrate", "CalibrationResult",
           "write_calibrated", "card_change_table", "DEFAULT_PARAMETERS", "DEFAULT_START",
           "PARAMETERS"]

#: the adjustments the default calibration varies: the carcass stack thickness (not printed),
#: the under-tread modulus (a suspect card) and the tread compound's modulus
DEFAULT_PARAMETERS = ("carcass_thickness_scale", "under_tread_modulus_scale",
                      "tread_rubber_modulus_scale")
#: where it starts: the printed cards and the assumed thicknesses
DEFAULT_START = {"carcass_thickness_scale": 1.0, "under_tread_modulus_scale": 1.0,
                 "tread_rubber_modulus_scale": 1.0}
#: held in every evaluation unless ``fixed`` is given: the carcass cords as a balanced
#: bias-ply pair at a typical crown angle (35 deg from the circumferential direction) instead
#: of the printed 0/90 deg layers, which no bias-ply tire has and which carry no in-plane shear
DEFAULT_FIXED = {"carcass_crown_angle_deg": 35.0}

_SYMBOLS = ("k_tot", "k_l", "k_cx")
_ANGLE_UNIT_DEG = 10.0  # one unit of the angle coordinate


class CalibrationError(RuntimeError):
    """An evaluation gave no usable stiffness (a rig did not reach its load or force)."""


@dataclass(frozen=True)
class Target:
    """A measured stiffness: ``symbol`` (``k_tot``, ``k_l``, ``k_cx``), ``value_N_per_m``,
    the test's ``pressure_Pa``, vertical ``load_N`` (None for the ramp) and applied
    tangential ``force_N`` (None for the ramp)."""

    symbol: str
    value_N_per_m: float
    pressure_Pa: float
    load_N: float | None
    force_N: float | None
    test: str


def measured_targets(path=None) -> dict[str, Target]:
    """The three measured stiffnesses from ``hlfs_tire_validation_measured.csv`` (package
    copy, read through :func:`rigidring.reference.data_path`), in SI.

    Raises
    ------
    DataFileError
        A missing row (k_tot, k_l, k_cx), a unit other than N/mm, or a cell that is not a
        number (names row and column).
    """
    if path is None:
        from rigidring.reference import data_path

        path = data_path("hlfs_tire_validation_measured.csv")
    out: dict[str, Target] = {}
    with open(path, newline="") as fh:
        for rownum, row in enumerate(csv.DictReader(fh), start=2):
            sym = (row.get("quantity") or "").strip()
            if sym not in _SYMBOLS:
                continue
            if (row.get("unit") or "").strip() != "N/mm":
                raise DataFileError(path, f"expected unit N/mm for {sym}, got {row.get('unit')!r}",
                                    row=rownum, column="unit")

            def num(col, optional=False):
                text = (row.get(col) or "").strip()
                if optional and (text == "" or text == "ramp"):
                    return None
                try:
                    return float(text)
                except ValueError:
                    raise DataFileError(path, f"expected a number, got {text!r}", row=rownum,
                                        column=col) from None

            out[sym] = Target(sym, num("measured") * 1e3, num("inflation_kPa") * 1e3,
                              num("vertical_load_N", True), num("applied_load_N", True),
                              row["test"])
    missing = set(_SYMBOLS) - set(out)
    if missing:
        raise DataFileError(path, f"no rows for {sorted(missing)} (quantity column)")
    return out


@dataclass(frozen=True)
class RigSettings:
    """The measured-condition rig settings: how the three stiffness rigs are run at the
    conditions of ``hlfs_tire_validation_measured.csv`` (SI). One definition serves the
    calibration (:func:`evaluate`) and the validation runner (:mod:`fe_backend.validation`,
    ``ValidationSettings.rigs``), so a calibrated set validates to the numbers it was fitted
    to. The loads, forces and pressures come from the measured targets (:class:`Target`);
    these are the numerical settings.

    Parameters
    ----------
    mesh : str, default ``"coarse"`` (or a dict of :class:`fe_backend.tire.mesh.MeshResolution`
        fields)
    lug_count : int, optional (default the HLFS 42 lugs; 0 for a smooth tire)
    integration : str, default ``"lugs"``
        Hexahedron rule by part (:data:`fe_backend.tire.model.INTEGRATION`): selectively
        reduced lugs (one-point lugs fold under tangential shear).
    target_dt_s : float (s) or None, default 4e-6
        Mass scaling (the coarse tire's stable step is 2.75 us unscaled; reported); None: no
        scaling. 10 us (the default until session 7) added 106 % mass to the shipped tire and
        546 % to one with an 8 mm tread base; the slow modes of the heavy tire then rang
        through the short hold and the lateral stiffness depended on the scaling (shipped
        tire 148-159 N/mm at 10 us against 162-174 at 4 us; 8 mm base 354 against 238).
    vertical_load_N : float (N), default 6000
        Applied load of the vertical ramp (k_tot = this load over the deflection at it,
        Eq. 6-1).
    press_speed_m_per_s : float (m/s), default 0.25
    lateral_speed_m_per_s, longitudinal_speed_m_per_s : float (m/s), defaults 0.05, 0.1
        Rim speeds of the displacement-controlled tangential rigs.
    hold_s : float (s), default 0.04
    relaxation_alpha_per_s : float (1/s) or None, default 300
        Dynamic relaxation of the tangential rigs (``relaxation_alpha_per_s`` of
        :class:`fe_backend.rigs.LateralStiffnessRig` and ``LongitudinalStiffnessRig``: mass-
        proportional damping on every node from the end of the press through the hold),
        about critical for the pressed tire's slow lateral mode, so that the held force
        converges to the static one within the hold (shipped tire at 4 us: within 0.1 % after
        30 ms) instead of ringing (+-50 N around 420 N without it). The vertical ramp is not
        damped (its secant is read while pressing).
    inflation_s, settle_s : float (s), defaults 0.02, 0.01
    threads : int, default 1 (not part of :meth:`key`: results are thread-count independent)
    """

    mesh: object = "coarse"
    lug_count: int | None = None
    integration: str = "lugs"
    target_dt_s: float | None = 4e-6
    vertical_load_N: float = 6000.0
    press_speed_m_per_s: float = 0.25
    lateral_speed_m_per_s: float = 0.05
    longitudinal_speed_m_per_s: float = 0.1
    hold_s: float = 0.04
    relaxation_alpha_per_s: float | None = 300.0
    inflation_s: float = 0.02
    settle_s: float = 0.01
    threads: int = 1

    def __post_init__(self) -> None:
        from .model import INTEGRATION

        if self.integration not in INTEGRATION:
            raise ValueError(f"RigSettings.integration must be one of {sorted(INTEGRATION)}, "
                             f"got {self.integration!r}")
        for name in ("vertical_load_N", "press_speed_m_per_s", "lateral_speed_m_per_s",
                     "longitudinal_speed_m_per_s", "hold_s", "inflation_s", "settle_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"RigSettings.{name} must be a positive number, got {v!r}")

    def resolution(self):
        from .mesh import MeshResolution

        if isinstance(self.mesh, str):
            return self.mesh
        return MeshResolution(**dict(self.mesh))

    def key(self, symbols: Sequence[str] = _SYMBOLS) -> dict:
        """The settings that the rigs of ``symbols`` use (JSON-ready; no ``threads``)."""
        d = asdict(self)
        d.pop("threads")
        d["mesh"] = self.mesh if isinstance(self.mesh, str) else dict(self.mesh)
        used = {f for s in symbols for f in _RIG_FIELDS[s]}
        return {k: v for k, v in d.items() if k in used}

    def tire(self, adjustments: Mapping | None = None, material_set: str = "printed"):
        """The HLFS tire of these settings (mesh, lugs, integration) with the material set
        and the card ``adjustments``."""
        from .mesh import TireGeometry
        from .model import hlfs_tire

        geom = (TireGeometry.hlfs(lug_count=self.lug_count) if self.lug_count is not None
                else None)
        return hlfs_tire(self.resolution(), geometry=geom, material_set=material_set,
                         card_adjustments=dict(adjustments or {}),
                         integration=self.integration)


_TIRE_FIELDS = ("mesh", "lug_count", "integration", "target_dt_s", "press_speed_m_per_s",
                "hold_s", "inflation_s", "settle_s")
#: the :class:`RigSettings` fields each rig reads
_RIG_FIELDS = {"k_tot": _TIRE_FIELDS + ("vertical_load_N",),
               "k_l": _TIRE_FIELDS + ("lateral_speed_m_per_s", "relaxation_alpha_per_s"),
               "k_cx": _TIRE_FIELDS + ("longitudinal_speed_m_per_s",
                                       "relaxation_alpha_per_s")}

#: the tangential rigs at the measured condition: symbol -> (rig class name in
#: :mod:`fe_backend.rigs`, :class:`RigSettings` speed field, further rig arguments). The
#: rig's force field is its ``FORCE_FIELD`` (set to the target's applied force).
TANGENTIAL_RIGS = {"k_l": ("LateralStiffnessRig", "lateral_speed_m_per_s",
                           {"control": "displacement"}),
                   "k_cx": ("LongitudinalStiffnessRig", "longitudinal_speed_m_per_s", {})}


def _common(st: RigSettings) -> dict:
    return dict(target_dt_s=st.target_dt_s, threads=st.threads, inflation_s=st.inflation_s,
                settle_s=st.settle_s, press_speed_m_per_s=st.press_speed_m_per_s,
                hold_s=st.hold_s)


def tangential_rig(symbol: str, target: Target, settings: RigSettings):
    """The rig that measures ``symbol`` (``k_l`` or ``k_cx``) at ``target``'s condition
    (pressure, vertical load, applied force) with ``settings``: displacement control, no
    release (only the static stiffness is measured)."""
    from .. import rigs

    cls_name, speed_field, extra = TANGENTIAL_RIGS[symbol]
    cls = getattr(rigs, cls_name)
    return cls(pressure_Pa=target.pressure_Pa, load_N=target.load_N,
               **{cls.FORCE_FIELD: target.force_N},
               speed_m_per_s=getattr(settings, speed_field), release_s=0.0,
               relaxation_alpha_per_s=settings.relaxation_alpha_per_s,
               **extra, **_common(settings))


def vertical_rig(target: Target, settings: RigSettings):
    """The vertical ramp rig at ``target``'s pressure to ``settings.vertical_load_N``."""
    from ..rigs.vertical import VerticalStiffnessRig

    c = _common(settings)
    return VerticalStiffnessRig(pressure_Pa=target.pressure_Pa, load_N=settings.vertical_load_N,
                                **c)


def vertical_result(out: dict, load_N: float) -> dict:
    """What a vertical ramp run ``out`` (:meth:`VerticalStiffnessRig.run`) measured:
    ``k_tot_N_per_m``, the study's Eq. 6-1 (``load_N`` over the rim deflection where the
    ground force first reaches it, :func:`secant_at_load`: the value compared with the
    measured 250 N/mm and calibrated); as named details of the progressive curve, the OLS
    slope of ground force on rim deflection over 20-100 % of ``load_N`` up to where the load
    is first reached ``k_tot_slope_N_per_m``, the slope below 2 kN
    ``k_tot_below_2kN_N_per_m``, identify's automatic-window value
    ``k_tot_identify_N_per_m`` and its largest-force secant ``k_tot_secant_N_per_m``;
    ``deflection_at_load_m``, ``largest_force_N``, ``reached_load``; NaN where not
    measurable."""
    from identify.procedures import vertical_stiffness_ramp
    from identify.slopes import ols_line

    h, run = out["history"], out["run"]
    defl = out["record"].columns["deflection"]
    force = out["record"].columns["force"]
    reached = bool(run["reached_load"])
    t_stop = h["t_s"][int(np.argmax(force >= load_N))] if reached else h["t_s"][-1]
    before = h["t_s"] <= t_stop
    up = (force >= 0.2 * load_N) & before
    nan = float("nan")
    k_tot, x_load = secant_at_load(defl, force, load_N) if reached else (nan, nan)
    k_slope = float(ols_line(defl[up], force[up])[0]) if reached and up.sum() >= 3 else nan
    low = (force > 0) & (force <= 2000.0) & before
    k_low = float(ols_line(defl[low], force[low])[0]) if low.sum() >= 3 else nan
    press = before & (force > 0)
    try:
        ident = vertical_stiffness_ramp(defl[press], force[press])
        k_ident, k_sec = float(ident.value["k_tot"]), float(ident.details["k_tot_secant"])
    except ValueError:
        k_ident = k_sec = nan
    return {"k_tot_N_per_m": k_tot, "k_tot_slope_N_per_m": k_slope,
            "k_tot_identify_N_per_m": k_ident,
            "k_tot_secant_N_per_m": k_sec, "k_tot_below_2kN_N_per_m": k_low,
            "deflection_at_load_m": x_load if reached else (
                float(defl[before].max()) if before.any() else nan),
            "largest_force_N": float(force.max()), "reached_load": reached}


def evaluate(adjustments: Mapping[str, float], settings: RigSettings | None = None,
             targets: Mapping[str, Target] | None = None,
             symbols: Sequence[str] = ("k_tot", "k_l", "k_cx"),
             material_set: str = "printed") -> dict:
    """Run the stiffness rigs of ``symbols`` (default all three: ``k_tot`` vertical, ``k_l``
    lateral, ``k_cx`` longitudinal) on the HLFS tire of ``settings`` with the card
    ``adjustments`` (applied on ``material_set``); the stiffnesses of the rigs not run are
    NaN.

    Returns
    -------
    dict
        ``k_tot_N_per_m`` (Eq. 6-1 secant at the applied load), ``k_l_N_per_m``,
        ``k_cx_N_per_m``, the vertical details of :func:`vertical_result` (20-100 % slope,
        slope below 2 kN, identify's automatic window and secant), the tangential
        loading-branch slopes and held displacements and vertical forces,
        ``energy_balance_error_1`` (largest of all stages), ``wall_s``,
        ``mass_scaling_added_fraction``, ``reached`` (all loads reached), ``symbols`` (the
        rigs run).
    """
    st = settings if settings is not None else RigSettings()
    tg = targets if targets is not None else measured_targets()
    symbols = _check_symbols(symbols)
    w0 = time.perf_counter()
    nan = float("nan")
    out = {f"{s}_N_per_m": nan for s in _SYMBOLS}
    out.update({"k_tot_slope_N_per_m": nan, "k_tot_identify_N_per_m": nan,
                "k_tot_secant_N_per_m": nan, "symbols": list(symbols)})
    errs, reached = [], []
    for sym in symbols:
        tire = st.tire(adjustments, material_set)
        if sym == "k_tot":
            vert = vertical_rig(tg["k_tot"], st).run(tire)
            v = vertical_result(vert, st.vertical_load_N)
            out.update({k: v[k] for k in ("k_tot_N_per_m", "k_tot_slope_N_per_m",
                                          "k_tot_identify_N_per_m", "k_tot_secant_N_per_m",
                                          "k_tot_below_2kN_N_per_m", "deflection_at_load_m")})
            run = vert["run"]
            errs += [run["energy_balance_error_inflation_1"],
                     run["energy_balance_error_loading_1"]]
            reached.append(run["reached_load"])
        else:
            res = tangential_rig(sym, tg[sym], st).run(tire)
            run = res["run"]
            errs.append(run["energy_balance_error_1"])
            reached.append(run["reached_force"])
            pre = {"k_l": "lateral", "k_cx": "longitudinal"}[sym]
            out.update({f"{sym}_N_per_m": float(res[f"{sym}_N_per_m"]),
                        f"{sym}_slope_N_per_m": float(res[f"{sym}_slope_N_per_m"]),
                        f"{pre}_displacement_hold_m": float(run["displacement_hold_m"]),
                        f"{pre}_ground_fz_hold_N": float(run["ground_fz_hold_N"])})
        out.setdefault("dt_s", float(run["dt_s"]))
        out.setdefault("mass_scaling_added_fraction",
                       float(run["mass_scaling"]["added_mass_fraction"]))
    out.update({"energy_balance_error_1": float(max(errs)), "reached": bool(all(reached)),
                "wall_s": time.perf_counter() - w0})
    return out


def _check_symbols(symbols) -> tuple:
    symbols = tuple(symbols)
    bad = [s for s in symbols if s not in _SYMBOLS]
    if not symbols or bad or len(set(symbols)) != len(symbols):
        raise ValueError(f"symbols must be distinct names from {list(_SYMBOLS)}, got "
                         f"{list(symbols)}")
    return tuple(s for s in _SYMBOLS if s in symbols)


class EvaluationCache:
    """One JSON file per evaluation in ``directory`` (created), named by the SHA-1 of the
    adjustments (rounded to 12 significant digits), the settings and the targets."""

    VERSION = 4  # 4: k_tot is the Eq. 6-1 secant at the applied load

    def __init__(self, directory):
        self.dir = Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)

    @staticmethod
    def key(adjustments: Mapping, settings_key: Mapping, targets: Mapping) -> str:
        # a scale of exactly 1 changes nothing: left out, so that calibrations varying
        # different parameters share their start evaluation
        doc = {"v": EvaluationCache.VERSION,
               "p": {k: float(f"{float(v):.12g}") for k, v in sorted(adjustments.items())
                     if not (k.endswith("_scale") and float(v) == 1.0)},
               "s": settings_key,
               "t": {k: asdict(v) if isinstance(v, Target) else v
                     for k, v in sorted(targets.items())}}
        return hashlib.sha1(json.dumps(doc, sort_keys=True).encode()).hexdigest()

    def get(self, key: str) -> dict | None:
        p = self.dir / f"{key}.json"
        if not p.exists():
            return None
        try:
            return json.loads(p.read_text())["result"]
        except (json.JSONDecodeError, KeyError):
            return None  # a torn write: evaluate again

    def put(self, key: str, adjustments: Mapping, result: Mapping) -> None:
        from rigidring._io import atomic_write

        text = json.dumps({"adjustments": dict(adjustments), "result": dict(result)}, indent=1,
                          sort_keys=True)
        atomic_write(self.dir / f"{key}.json", lambda fh: fh.write(text))


def _default_value(name: str) -> float:
    """The shipped value of a parameter: 35 deg for an angle, 1 for a scale, the
    :class:`TireGeometry` default for a dimension."""
    if name in DIMENSION_PARAMETERS:
        from .mesh import TireGeometry

        return float(getattr(TireGeometry.hlfs(), name))
    return 35.0 if name.endswith("_deg") else 1.0


def _to_u(name: str, value: float) -> float:
    return value / _ANGLE_UNIT_DEG if name.endswith("_deg") else math.log(value)


def _from_u(name: str, u: float) -> float:
    return u * _ANGLE_UNIT_DEG if name.endswith("_deg") else math.exp(u)


#: physically defensible ranges of the card adjustments (the calibration never leaves them):
#: crown angles of bias-ply carcasses (25-45 deg from the circumferential direction); a cord
#: or parent modulus within a factor 3 of the printed 800 MPa; the unprinted carcass stack
#: (3 x 1 mm assumed) between 1.5 and 9 mm (a 4-8 ply-rating bias carcass is 3-8 mm);
#: the sidewall compound within a factor 2 of its card; the tread compound (printed shear
#: modulus 2 (C10 + C01) = 6.26 MPa, about three times a typical lug compound's 1.5-2.3 MPa
#: at Shore A 60-70) from x0.25 (1.57 MPa) to x2, the lugs alone likewise; the under-tread
#: card (G 0.47 MPa printed) from half up to the tread card's modulus (x13); the lower
#: sidewall tied to the rim from 10 mm up to 100 mm above the bead seat (65 % of the 154 mm
#: section height): the tie is the membrane flank's only stand-in for the stiffness of the
#: bead region (bead bundle, filler, ply turn-ups, chafer), whose reach is not printed
PARAMETER_BOUNDS = {"carcass_crown_angle_deg": (25.0, 45.0),
                    "carcass_cord_modulus_scale": (1 / 3, 3.0),
                    "carcass_parent_modulus_scale": (1 / 3, 3.0),
                    "carcass_thickness_scale": (0.5, 3.0),
                    "flank_carcass_thickness_scale": (0.5, 3.0),
                    "tread_rubber_modulus_scale": (0.25, 2.0),
                    "lug_rubber_modulus_scale": (0.25, 2.0),
                    "sidewall_rubber_modulus_scale": (0.5, 2.0),
                    "under_tread_modulus_scale": (0.5, 13.0),
                    "rim_flange_height_m": (0.010, 0.100),
                    "tread_base_m": (0.006, 0.025),
                    "sidewall_rubber_m": (0.004, 0.020),
                    "rim_width_m": (0.1524, 0.2032)}


def _clip_u(name: str, u: float, bounds: Mapping | None = None) -> float:
    lo, hi = (bounds or PARAMETER_BOUNDS)[name]
    return min(max(u, _to_u(name, lo)), _to_u(name, hi))


@dataclass
class CalibrationResult:
    """What :func:`calibrate` found: ``parameters`` (card adjustments), ``achieved``
    (stiffnesses, N/m), ``residuals`` (``k / k_measured - 1``), ``converged``, the list of
    ``evaluations`` (adjustments, stiffnesses) and ``iterations`` (accepted steps)."""

    parameters: dict
    achieved: dict
    residuals: dict
    converged: bool
    evaluations: list = field(default_factory=list)
    iterations: list = field(default_factory=list)
    targets: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    best_evaluation: dict = field(default_factory=dict)
    start: dict = field(default_factory=dict)
    symbols: list = field(default_factory=lambda: list(_SYMBOLS))
    bounds: dict = field(default_factory=dict)
    jacobian_settings: dict | None = None


def calibrate(parameters: Sequence[str] = DEFAULT_PARAMETERS, start: Mapping | None = None, *,
              settings: RigSettings | None = None, targets: Mapping | None = None,
              tolerance: float = 0.05, max_evaluations: int = 16, fd_step: float = 0.3,
              max_step: float = 0.7, lambda0: float = 1e-3, cache_dir=None,
              fixed: Mapping | None = None,
              evaluate_fn: Callable[[dict], dict] | None = None,
              log: Callable[[str], None] | None = None,
              symbols: Sequence[str] = ("k_tot", "k_l", "k_cx"),
              bounds: Mapping | None = None,
              jacobian_settings: RigSettings | None = None) -> CalibrationResult:
    """Adjust ``parameters`` so that the model's k_tot, k_l, k_cx (or the subset
    ``symbols``) match ``targets``.

    Parameters
    ----------
    parameters : names in :data:`PARAMETERS` (card adjustments and unprinted dimensions; at
        most one per calibrated symbol)
    start : {name: value}, default :data:`DEFAULT_START` (or 1 for a scale, 35 deg for an
        angle)
    settings : RigSettings, default ``RigSettings()`` (the measured-condition rig settings)
    targets : {symbol: Target}, default :func:`measured_targets`
    tolerance : float (1), default 0.05
        Stop when every ``|k / k_measured - 1| < tolerance``.
    max_evaluations : int, default 16
        Budget of model evaluations (cache hits included).
    fd_step : float, default 0.3
        Forward-difference step in the coordinates (0.3 = 35 % in a scale, 3 deg): large
        enough that the stiffness change stands well above the few-per-cent scatter of a
        rig's estimate.
    max_step : float, default 0.7
        Largest step in each coordinate (a box trust region; 0.7 = a factor 2 in a scale).
    lambda0 : float, default 1e-3
        Initial Levenberg-Marquardt damping.
    cache_dir : path, optional
        Evaluations stored here (resume after an interruption).
    fixed : {name: value}, optional
        Adjustments held constant (applied in every evaluation); default
        :data:`DEFAULT_FIXED` (crown angle 35 deg); ``{}`` for none.
    evaluate_fn : callable ``adjustments -> {"k_tot_N_per_m", ...}``, optional
        Replaces :func:`evaluate` (tests use a closed-form model).
    log : callable ``str -> None``, optional
        Progress messages.
    symbols : subset of ``("k_tot", "k_l", "k_cx")``, default all three
        The stiffnesses fitted (and the only rigs run per evaluation); e.g. ``("k_tot",
        "k_l")`` while the longitudinal stiffness is not measurable.
    bounds : {name: (low, high)}, optional
        Ranges the varied parameters stay in (default :data:`PARAMETER_BOUNDS`); a start
        outside them is refused.
    jacobian_settings : RigSettings, optional
        Two-fidelity Gauss-Newton: the forward-difference Jacobian is taken with these
        cheaper settings (e.g. a coarser mesh; the residual at the same point is evaluated
        with them too, so only the sensitivities are borrowed), while every residual that
        decides a step is evaluated with ``settings``; Broyden's update after each accepted
        step corrects the borrowed Jacobian with the ``settings`` model's own change. With
        ``evaluate_fn`` given, it is called as ``evaluate_fn(adjustments, settings)``.
    """
    names = tuple(parameters)
    symbols = _check_symbols(symbols)
    if not names or len(names) > len(symbols) or len(set(names)) != len(names):
        raise ValueError(f"calibrate: give one to {len(symbols)} distinct parameters (one per "
                         f"fitted stiffness {list(symbols)}), got {names}")
    for n in (*names, *(fixed or {})):
        if n not in PARAMETERS:
            raise ValueError(f"calibrate: unknown parameter {n!r}; expected names from "
                             f"{sorted(PARAMETERS)}")
    if not (0 < tolerance < 1):
        raise ValueError(f"calibrate: tolerance must be in (0, 1), got {tolerance!r}")
    st = settings if settings is not None else RigSettings()
    tg = dict(targets) if targets is not None else measured_targets()
    fixed = dict(DEFAULT_FIXED if fixed is None else fixed)
    fixed = {k: v for k, v in fixed.items() if k not in names}
    base = {n: DEFAULT_START.get(n, _default_value(n)) for n in names}
    base.update({n: v for n, v in (start or {}).items() if n in names})
    bnd = dict(PARAMETER_BOUNDS)
    bnd.update(bounds or {})
    for n in names:
        lo, hi = bnd[n]
        if not (lo <= base[n] <= hi):
            raise ValueError(f"calibrate: start {n}={base[n]!r} outside its bounds [{lo}, {hi}]")
    cache = EvaluationCache(cache_dir) if cache_dir is not None else None
    two = jacobian_settings is not None
    if evaluate_fn is None:
        def fn(adj, sett):
            return evaluate(adj, sett, tg, symbols=symbols)
    elif two:
        fn = evaluate_fn
    else:
        def fn(adj, sett):
            return evaluate_fn(adj)
    say = log or (lambda msg: None)
    evaluations: list = []
    kmeas = np.array([tg[s].value_N_per_m for s in symbols])

    def skey_of(sett):
        k = sett.key(symbols)
        k["symbols"] = list(symbols)
        return k

    skey = skey_of(st)
    jst = jacobian_settings if two else st
    jkey = skey_of(jst)

    def run(u: np.ndarray, cheap: bool = False) -> np.ndarray:
        adj = dict(fixed)
        adj.update({n: _from_u(n, float(x)) for n, x in zip(names, u)})
        sett, sk = (jst, jkey) if cheap else (st, skey)
        key = EvaluationCache.key(adj, sk, tg) if cache is not None else None
        res = cache.get(key) if cache is not None else None
        hit = res is not None
        if res is None:
            if len(evaluations) >= max_evaluations:
                raise _Budget()
            res = fn(adj, sett)
            if cache is not None:
                cache.put(key, adj, res)
        k = np.array([res[f"{s}_N_per_m"] for s in symbols], dtype=float)
        if not np.all(np.isfinite(k) & (k > 0)):
            raise CalibrationError(
                f"calibrate: the evaluation at {adj} gave stiffnesses {symbols} = "
                f"{k} N/m: a rig did not reach its load or force (see its record in the "
                "cache's JSON)")
        evaluations.append({"adjustments": adj, "result": res, "cached": hit,
                            "jacobian_settings": bool(cheap)})
        say(f"eval {len(evaluations)}{' (cached)' if hit else ''}"
            f"{' [Jacobian settings]' if cheap else ''}: "
            + ", ".join(f"{n}={v:.4g}" for n, v in adj.items()) + " -> "
            + ", ".join(f"{s}={x / 1e3:.1f}" for s, x in zip(symbols, k)) + " N/mm")
        return np.log(k / kmeas)

    u = np.array([_to_u(n, base[n]) for n in names])
    u_lo = np.array([_to_u(n, bnd[n][0]) for n in names])
    u_hi = np.array([_to_u(n, bnd[n][1]) for n in names])
    iterations: list = []
    best = (math.inf, u.copy(), None)
    try:
        r = run(u)
        best = (float(r @ r), u.copy(), len(evaluations) - 1)
        J = None
        lam = lambda0
        while True:
            if np.all(np.abs(np.expm1(r)) < tolerance):
                break
            if J is None:
                J = np.empty((len(symbols), len(names)))
                r_j = run(u, cheap=True) if two else r
                for j in range(len(names)):
                    up = u.copy()
                    up[j] = _clip_u(names[j], u[j] + fd_step, bnd)
                    h = up[j] - u[j]
                    if h == 0.0:
                        up[j] = _clip_u(names[j], u[j] - fd_step, bnd)
                        h = up[j] - u[j]
                    J[:, j] = (run(up, cheap=two) - r_j) / h
            step = _bounded_step(J, r, lam, u, u_lo, u_hi, max_step)
            u_new = np.array([_clip_u(n, x, bnd) for n, x in zip(names, u + step)])
            r_new = run(u_new)
            if r_new @ r_new < r @ r:
                du = u_new - u
                # Broyden's rank-one update keeps J consistent with the accepted step
                J = J + np.outer((r_new - r) - J @ du, du) / float(du @ du)
                u, r = u_new, r_new
                lam = max(lam / 3.0, 1e-6)
                iterations.append({"adjustments": {n: _from_u(n, x) for n, x in zip(names, u)},
                                   "residuals": dict(zip(symbols, np.expm1(r).tolist())),
                                   "lambda": lam})
                if r @ r < best[0]:
                    best = (float(r @ r), u.copy(), len(evaluations) - 1)
            else:
                lam *= 10.0
                J = None  # the model is not as linear as J says: differentiate afresh
    except _Budget:
        say(f"calibrate: evaluation budget ({max_evaluations}) spent")
    _, u_best, i_best = best
    params = dict(fixed)
    params.update({n: _from_u(n, float(x)) for n, x in zip(names, u_best)})
    res = evaluations[i_best]["result"]
    achieved = {s: float(res[f"{s}_N_per_m"]) for s in symbols}
    resid = {s: achieved[s] / tg[s].value_N_per_m - 1.0 for s in symbols}
    return CalibrationResult(parameters=params, achieved=achieved, residuals=resid,
                             converged=bool(all(abs(v) < tolerance for v in resid.values())),
                             evaluations=evaluations, iterations=iterations,
                             targets={s: asdict(t) for s, t in tg.items()},
                             settings=skey, best_evaluation=res, start=dict(base),
                             symbols=list(symbols),
                             bounds={n: list(bnd[n]) for n in names},
                             jacobian_settings=jkey if two else None)


class _Budget(Exception):
    pass


def _bounded_step(J, r, lam, u, u_lo, u_hi, max_step):
    """The damped Gauss-Newton step inside the bounds: ``argmin |J du + r|^2 + lam |D du|^2``
    (``D^2 = diag(J^T J)``, Levenberg-Marquardt scaling) subject to ``u_lo <= u + du <=
    u_hi`` and ``|du_i| <= max_step`` (a box trust region), by bounded linear least squares
    (:func:`scipy.optimize.lsq_linear`). Unlike clipping an unconstrained step, it finds the
    best step along the bounds when the unconstrained optimum lies outside them."""
    from scipy.optimize import lsq_linear

    d = np.sqrt(lam * np.maximum(np.diag(J.T @ J), 1e-12))
    A = np.vstack([J, np.diag(d)])
    b = np.concatenate([-r, np.zeros(len(u))])
    lo = np.maximum(u_lo - u, -max_step)
    hi = np.minimum(u_hi - u, max_step)
    hi = np.maximum(hi, lo + 1e-15)  # u on a bound: a zero-width interval
    return lsq_linear(A, b, bounds=(lo, hi)).x


def card_change_table(parameters: Mapping[str, float], cards: dict | None = None) -> list[dict]:
    """Rows ``{"card", "quantity", "printed", "calibrated", "unit", "change_1"}`` comparing the
    printed cards with the cards after ``parameters`` (SI values; ``change_1`` is the relative
    change, None for angles); a dimension of :data:`DIMENSION_PARAMETERS` is compared with
    its shipped (assumed, unprinted) value under the card ``"dimension (not printed)"``."""
    from .materials import adjust_cards

    from .mesh import TireGeometry

    printed = cards if cards is not None else hlfs_material_cards()
    card_adj, dims = split_adjustments(parameters)
    new = adjust_cards(printed, card_adj)
    shipped = TireGeometry.hlfs()
    rows = [{"card": "dimension (not printed)", "quantity": k,
             "printed": float(getattr(shipped, k)), "calibrated": v, "unit": "m",
             "change_1": v / float(getattr(shipped, k)) - 1.0}
            for k, v in sorted(dims.items()) if v != getattr(shipped, k)]
    for pid in sorted(printed):
        for key, unit in (("C10_Pa", "Pa"), ("C01_Pa", "Pa"), ("parent_E_Pa", "Pa"),
                          ("layer1_E_Pa", "Pa"), ("layer2_E_Pa", "Pa"),
                          ("layer1_angle_deg", "deg"), ("layer2_angle_deg", "deg"),
                          ("thickness_scale", "1"), ("flank_thickness_scale", "1")):
            if key not in printed[pid] and key not in new[pid]:
                continue
            a = float(printed[pid].get(key, 1.0))
            b = float(new[pid].get(key, 1.0))
            if a == b:
                continue
            rows.append({"card": f"{pid} {printed[pid]['component']}", "quantity": key,
                         "printed": a, "calibrated": b, "unit": unit,
                         "change_1": None if unit == "deg" or a == 0 else b / a - 1.0})
    return rows


def write_calibrated(result: CalibrationResult, path=None, *, verification: Mapping | None = None
                     ) -> Path:
    """Write ``result`` as the package's calibrated material set (default
    ``fe_backend/tire/data/hlfs_calibrated.json``): the procedure, the parameters and their
    change from the printed cards, the targets, achieved values, residuals and the
    evaluation log; ``verification`` (e.g. the same stiffnesses at full settings) is stored
    beside them."""
    from rigidring._io import atomic_write

    from .model import CALIBRATED_PATH

    path = CALIBRATED_PATH if path is None else Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {
        "format": "fe_backend.tire calibrated material set v1",
        "tire": "HLFS 220/70B16",
        "procedure": ("fe_backend.tire.calibrate.calibrate: damped Gauss-Newton "
                      "(Levenberg-Marquardt, forward-difference Jacobian, Broyden updates) in "
                      "log-scale / 10-deg coordinates on the log ratios of k_tot (vertical "
                      "ramp, Eq. 6-1: applied load over the deflection at it), k_l (lateral, displacement "
                      "control, steady force / displacement) and k_cx (longitudinal, same) to "
                      "the measured values; rigs in fe_backend.rigs with the settings below"),
        "parameters": dict(result.parameters),
        "start": dict(result.start),
        "parameter_meaning": {k: PARAMETERS[k][1] for k in result.parameters},
        "card_changes": card_change_table(result.parameters),
        "targets_N_per_m": {s: t["value_N_per_m"] for s, t in result.targets.items()},
        "target_conditions": result.targets,
        "achieved_N_per_m": dict(result.achieved),
        "residuals_1": dict(result.residuals),
        "converged": result.converged,
        "settings": result.settings,
        "parameter_bounds": dict(result.bounds),
        "jacobian_settings": result.jacobian_settings,
        "evaluation_details": result.best_evaluation,
        "calibrated_symbols": list(result.symbols),
        "not_calibrated": [s for s in _SYMBOLS if s not in result.symbols],
        "evaluations": [{"adjustments": e["adjustments"],
                         "jacobian_settings": e.get("jacobian_settings", False),
                         "k_N_per_m": {s: e["result"][f"{s}_N_per_m"] for s in result.symbols}}
                        for e in result.evaluations],
    }
    if verification is not None:
        doc["verification"] = dict(verification)
    text = json.dumps(doc, indent=1, sort_keys=False) + "\n"
    atomic_write(path, lambda fh: fh.write(text))
    return path
