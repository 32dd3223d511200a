"""The FE tire as an object: mesh + material cards + rim, assembled into element sets and an
:class:`~fe_backend.tire.solver.ExplicitModel`.

The HLFS 220/70B16 preset (:func:`hlfs_tire`) takes the dimensions from ``hlfs_tire.json`` and
the material cards (Tables 3-1..3-4) from ``hlfs_tire_materials.csv``, both read through
``rigidring.reference.data_path`` (package data; nothing is read from outside the package).
What the study does not print is an explicit, overridable assumption here: membrane layer
thicknesses, rim inertia, rim width (7.00 in) and rim flange height (25 mm: the lower
sidewall tied to the rim), see :class:`fe_backend.tire.mesh.TireGeometry`.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from .elements import HexSet, MembraneSet, PressureSet
from .materials import (FibreLayer, IsotropicSheet, Laminate, MooneyRivlin, adjust_cards,
                        hlfs_material_cards)
from .mesh import PART_NAMES, MeshResolution, TireGeometry, TireMesh, build_tire_mesh
from .solver import ExplicitModel, RigidBody

__all__ = ["MembraneThickness", "TireFEModel", "hlfs_tire", "hlfs_sidewall_damping",
           "rubber_cards", "laminate_cards", "MATERIAL_SETS", "calibrated_set",
           "CALIBRATED_PATH", "INTEGRATION", "DIMENSION_PARAMETERS", "split_adjustments"]

#: ``hlfs_tire(material_set=...)``: the printed cards, or the cards adjusted by the calibration
#: to the measured stiffnesses (:mod:`fe_backend.tire.calibrate`, package data
#: ``fe_backend/tire/data/hlfs_calibrated.json``).
MATERIAL_SETS = ("printed", "calibrated")

CALIBRATED_PATH = Path(__file__).parent / "data" / "hlfs_calibrated.json"

#: the tire's unprinted dimensions (:class:`TireGeometry` fields, m) that a calibrated set may
#: hold beside the card adjustments (:data:`fe_backend.tire.materials.CARD_PARAMETERS`):
#: name -> (unit, meaning). The study prints none of them; the shipped values are assumptions.
DIMENSION_PARAMETERS = {
    "rim_flange_height_m": (
        "m", "height above the bead seat up to which the lower sidewall is tied to the rim "
        "(bead bundle, apex and ply turn-ups against the flange; 0.025 m shipped)"),
    "tread_base_m": (
        "m", "rubber thickness between the crown plies and the lug roots (the under-tread "
        "layer of card 2; 0.015 m shipped)"),
    "sidewall_rubber_m": (
        "m", "rubber thickness outside the carcass on the flanks (0.008 m shipped)"),
    "rim_width_m": (
        "m", "rim width between the flanges (7.00 in = 0.1778 m shipped; the study gives the "
        "rim diameter only)"),
}


def split_adjustments(adjustments) -> tuple[dict, dict]:
    """``(card adjustments, dimensions)``: a parameter dict of a calibration split into the
    card adjustments and the :data:`DIMENSION_PARAMETERS` (TireGeometry fields, m)."""
    adj = dict(adjustments or {})
    dims = {k: float(adj.pop(k)) for k in list(adj) if k in DIMENSION_PARAMETERS}
    return adj, dims


def calibrated_set(path=None) -> dict:
    """The calibrated material set (the JSON document written by
    :func:`fe_backend.tire.calibrate.write_calibrated`): ``parameters`` (card adjustments,
    :data:`fe_backend.tire.materials.CARD_PARAMETERS`), ``targets``, ``achieved``,
    ``residuals``, ``procedure``, ``settings``.

    Raises
    ------
    DataFileError
        The file is missing, not JSON, or has no ``parameters`` object.
    """
    from rigidring.errors import DataFileError

    path = CALIBRATED_PATH if path is None else Path(path)
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise DataFileError(path, "no calibrated material set here; run `rigidring fe "
                            "calibrate --write` to make it") from None
    except json.JSONDecodeError as exc:
        raise DataFileError(path, f"not valid JSON: {exc}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("parameters"), dict):
        raise DataFileError(path, "expected a JSON object with a 'parameters' object",
                            column="parameters")
    return doc

RUBBER_PARTS = (1, 2, 3, 4, 5)
SIDEWALL_PARTS = (4, 5, 6)

#: ``hlfs_tire(integration=...)``: the rubber parts whose hexahedra use selectively reduced
#: integration (2x2x2 isochoric, one-point volumetric; no hourglass mode); the others stay
#: one-point with hourglass stiffness. ``"lugs"``: the lugs (tread, part 1), which the
#: one-point rule lets fold under longitudinal shear; ``"tread"``: lugs and under tread.
INTEGRATION = {"one_point": (), "lugs": (1,), "tread": (1, 2), "rubber": RUBBER_PARTS}


@dataclass(frozen=True)
class MembraneThickness:
    """Layer thicknesses (m) of the membrane cards; the study does not print them.

    ``carcass_*``: card 6 (sidewall carcass, also continued under the crown);
    ``plies_*``: card 7 (the 6 belt plies, crown only), each of the parent sheet and the two
    cord layers.
    """

    carcass_parent_m: float = 1.0e-3
    carcass_layer_m: float = 1.0e-3
    plies_parent_m: float = 2.0e-3
    plies_layer_m: float = 2.0e-3


def rubber_cards(cards: dict) -> dict[int, MooneyRivlin]:
    """Mooney-Rivlin cards by part id (1..5) from :func:`hlfs_material_cards` output."""
    out = {}
    for pid in RUBBER_PARTS:
        c = cards[pid]
        out[pid] = MooneyRivlin(c["C10_Pa"], c["C01_Pa"], c["poisson"], c["density_kg_m3"],
                                f"{pid} {c['component']}")
    return out


def _layers(card: dict, parent_m: float, layer_m: float) -> tuple:
    return (IsotropicSheet(card["parent_E_Pa"], card["parent_poisson"], parent_m),
            FibreLayer(card["layer1_E_Pa"], card["layer1_G_Pa"], card["layer1_angle_deg"],
                       layer_m),
            FibreLayer(card["layer2_E_Pa"], card["layer2_G_Pa"], card["layer2_angle_deg"],
                       layer_m))


def laminate_cards(cards: dict, thickness: MembraneThickness) -> dict[int, Laminate]:
    """Laminates by part id: 6 = card 6 (sidewall carcass); 7 = card 6 + card 7 stacked (the
    carcass runs under the crown, the belt plies lie on it), with the mass-weighted density.
    A card-6 ``thickness_scale`` (set by the ``carcass_thickness_scale`` adjustment)
    multiplies the carcass parent and layer thicknesses of ``thickness``; a card-6
    ``flank_thickness_scale`` (``flank_carcass_thickness_scale``) multiplies them once more in
    the flank (part 6) alone."""
    c6, c7 = cards[6], cards[7]
    f6 = float(c6.get("thickness_scale", 1.0))  # carcass_thickness_scale (adjust_cards)
    fl = f6 * float(c6.get("flank_thickness_scale", 1.0))
    l6 = _layers(c6, f6 * thickness.carcass_parent_m, f6 * thickness.carcass_layer_m)
    flank = _layers(c6, fl * thickness.carcass_parent_m, fl * thickness.carcass_layer_m)
    l7 = _layers(c7, thickness.plies_parent_m, thickness.plies_layer_m)
    t6 = sum(layer.thickness_m for layer in l6)
    t7 = sum(layer.thickness_m for layer in l7)
    rho7 = (c6["density_kg_m3"] * t6 + c7["density_kg_m3"] * t7) / (t6 + t7)
    return {6: Laminate(flank, c6["density_kg_m3"], "6 sidewall carcass"),
            7: Laminate(l6 + l7, rho7, "7 carcass + belt plies")}


def hlfs_sidewall_damping(pressure_Pa: float, drum_speed_rad_per_s: float = 5.55) -> float:
    """Mass-proportional sidewall damping ``alpha`` (1/s) of Table 3-5 at the nearest printed
    inflation pressure, for drum speed 5.55 or 11.1 rad/s (read from
    ``hlfs_sidewall_nodal_damping.csv`` through ``rigidring.reference.data_path``)."""
    from rigidring.reference import data_path

    col = {5.55: "alpha_at_drum_5p55_rad_s", 11.1: "alpha_at_drum_11p1_rad_s"}
    key = min(col, key=lambda s: abs(s - drum_speed_rad_per_s))
    path = data_path("hlfs_sidewall_nodal_damping.csv")
    with open(path, newline="") as fh:
        rows = [(float(r["inflation_kPa"]) * 1e3, float(r[col[key]])) for r in csv.DictReader(fh)]
    return min(rows, key=lambda r: abs(r[0] - pressure_Pa))[1]


@dataclass
class TireFEModel:
    """A meshed tire with its element sets and rim.

    Parameters
    ----------
    mesh : TireMesh
    rubber : {part id: MooneyRivlin}
    laminates : {part id: Laminate}
    rim_mass_kg : float (kg)
    rim_inertia_kg_m2 : (3, 3) float (kg m^2), about the wheel centre
    hourglass : float (1)
        Hourglass stiffness coefficient of the one-point hexahedra.
    integration : str, default ``"one_point"``
        Key of :data:`INTEGRATION`: which rubber parts use selectively reduced integration.
    """

    mesh: TireMesh
    rubber: dict
    laminates: dict
    rim_mass_kg: float = 30.0
    rim_inertia_kg_m2: np.ndarray = field(default_factory=lambda: np.diag([0.7, 1.24, 0.7]))
    hourglass: float = 0.05
    integration: str = "one_point"

    def __post_init__(self) -> None:
        m = self.mesh
        if self.integration not in INTEGRATION:
            raise ValueError(f"integration must be one of {sorted(INTEGRATION)}, got "
                             f"{self.integration!r}")
        hex_ids = sorted(self.rubber)
        mat_of = {pid: i for i, pid in enumerate(hex_ids)}
        missing = set(np.unique(m.hex_part).tolist()) - set(hex_ids)
        if missing:
            raise ValueError(f"no rubber card for hexahedron parts {sorted(missing)}")
        self.hexes = HexSet(m.X, m.hex_conn, [self.rubber[p] for p in hex_ids],
                            mat=np.array([mat_of[p] for p in m.hex_part]),
                            hourglass=self.hourglass,
                            rule=np.isin(m.hex_part, INTEGRATION[self.integration]).astype(int))
        lam_ids = sorted(self.laminates)
        lmat = {pid: i for i, pid in enumerate(lam_ids)}
        self.membranes = MembraneSet(m.X, m.tri_conn, [self.laminates[p] for p in lam_ids],
                                     mat=np.array([lmat[p] for p in m.tri_part]),
                                     direction=m.tri_direction)
        self.pressure_faces = PressureSet(m.n_nodes, m.tri_conn)

    @property
    def element_sets(self) -> list:
        return [self.hexes, self.membranes]

    @property
    def n_elements(self) -> int:
        return self.hexes.n_elements + self.membranes.n_elements

    def part_nodes(self, parts) -> np.ndarray:
        """Nodes of the elements of the given part ids."""
        m = self.mesh
        sel = [m.hex_conn[np.isin(m.hex_part, parts)].ravel(),
               m.tri_conn[np.isin(m.tri_part, parts)].ravel()]
        return np.unique(np.concatenate(sel))

    def tire_mass_kg(self) -> float:
        n = self.mesh.n_nodes
        return float(self.hexes.physical_mass(n).sum() + self.membranes.physical_mass(n).sum())

    def mass_by_part(self) -> dict[str, float]:
        m = self.mesh
        out = {}
        for p in np.unique(m.hex_part):
            sel = m.hex_part == p
            out[PART_NAMES[int(p)]] = float(np.sum(self.hexes.vol0[sel]
                                                   * self.hexes.rho[self.hexes.mat[sel]]))
        for p in np.unique(m.tri_part):
            sel = m.tri_part == p
            ms = self.membranes
            out[PART_NAMES[int(p)]] = float(np.sum(ms.area0[sel] * ms.areal_density[ms.mat[sel]]))
        return out

    def explicit_model(self, pressure_Pa=None, gravity_m_per_s2=(0.0, 0.0, 0.0),
                       sidewall_alpha_per_s: float = 0.0, rim_fixed=(True,) * 6,
                       rim_velocity=None, rim_load=None, contacts=(),
                       alpha_all_per_s: float = 0.0) -> ExplicitModel:
        """Assemble an :class:`ExplicitModel`.

        Parameters
        ----------
        pressure_Pa : callable ``t_s -> Pa``, optional
            Inflation pressure history (a follower load on the carcass).
        gravity_m_per_s2 : (3,) float (m/s^2)
        sidewall_alpha_per_s : float (1/s)
            Mass-proportional damping on the sidewall parts (4, 5, 6), as in the study.
        alpha_all_per_s : float (1/s)
            Additional damping on every node (e.g. for quasi-static inflation).
        rim_fixed, rim_velocity, rim_load
            See :class:`RigidBody` (dofs x, y, z, rx, ry, rz).
        contacts : sequence
            Contact objects (see :mod:`fe_backend.contact`).
        """
        n = self.mesh.n_nodes
        alpha = np.full(n, float(alpha_all_per_s))
        if sidewall_alpha_per_s:
            alpha[self.part_nodes(SIDEWALL_PARTS)] += sidewall_alpha_per_s
        body = RigidBody(nodes=self.mesh.bead_nodes, mass_kg=self.rim_mass_kg,
                         inertia_kg_m2=self.rim_inertia_kg_m2, centre_m=np.zeros(3),
                         fixed=rim_fixed, prescribed_velocity=rim_velocity, load=rim_load)
        return ExplicitModel(X=self.mesh.X, element_sets=self.element_sets,
                             pressure_faces=self.pressure_faces, pressure_Pa=pressure_Pa,
                             gravity_m_per_s2=np.asarray(gravity_m_per_s2, dtype=np.float64),
                             alpha_per_s=alpha, body=body, contacts=list(contacts))


def hlfs_tire(resolution: MeshResolution | str = "coarse", geometry: TireGeometry | None = None,
              thickness: MembraneThickness | None = None, cards: dict | None = None,
              hourglass: float = 0.05, rim_mass_kg: float | None = None,
              material_set: str = "printed", card_adjustments: dict | None = None,
              integration: str = "lugs") -> TireFEModel:
    """The HLFS 220/70B16 FE tire with the printed or the calibrated material cards.

    Parameters
    ----------
    resolution : ``"coarse"``, ``"standard"``, ``"fine"`` or MeshResolution
    geometry : TireGeometry, default ``TireGeometry.hlfs()``
    thickness : MembraneThickness, default assumed thicknesses
    cards : dict, default :func:`hlfs_material_cards` (override for calibration)
    hourglass : float (1)
    rim_mass_kg : float (kg), default ``hlfs_tire.json`` ``rim_mass_kg`` (30 kg)
    material_set : ``"printed"`` (default: Tables 3-1..3-4 as printed) or ``"calibrated"``
        (the printed cards with the adjustments of :func:`calibrated_set`, fitted to the
        measured vertical, lateral and longitudinal stiffnesses; the set's
        :data:`DIMENSION_PARAMETERS` replace the same fields of ``geometry``)
    card_adjustments : dict, optional
        Further adjustments (:data:`fe_backend.tire.materials.CARD_PARAMETERS`, and
        :data:`DIMENSION_PARAMETERS` replacing fields of ``geometry``) applied after the
        material set's, e.g. by the calibration itself.
    integration : str, default ``"lugs"``
        Hexahedron integration by part (:data:`INTEGRATION`): selectively reduced
        integration on the ``"lugs"`` (default: one-point lug hexahedra fold in their
        hourglass mode under tangential shear and went NaN rolling on soil; the selective
        lugs cost about 1.28 times per step on the coarse tire), the ``"tread"`` (lugs and
        under tread) or all ``"rubber"``; ``"one_point"`` everywhere (hourglass control).

    The rim's inertia is not printed: a thin ring at the rim radius is assumed,
    ``I_spin = m r^2``, ``I_x = I_z = m r^2 / 2``.
    """
    from rigidring.reference import tire_description

    desc = tire_description()
    g = geometry if geometry is not None else TireGeometry.hlfs()
    if material_set not in MATERIAL_SETS:
        raise ValueError(f"material_set must be one of {MATERIAL_SETS}, got {material_set!r}")
    cards = cards if cards is not None else hlfs_material_cards()
    # the calibrated set first, then the further adjustments: a scale in both multiplies, a
    # dimension in both takes the further value
    for adj in ((calibrated_set()["parameters"] if material_set == "calibrated" else {}),
                card_adjustments or {}):
        card_adj, dims = split_adjustments(adj)
        if card_adj:
            cards = adjust_cards(cards, card_adj)
        if dims:
            g = replace(g, **dims)
    th = thickness if thickness is not None else MembraneThickness()
    mesh = build_tire_mesh(g, resolution)
    m_rim = float(desc["rim_mass_kg"]) if rim_mass_kg is None else float(rim_mass_kg)
    r = g.rim_diameter_m / 2
    inertia = np.diag([0.5 * m_rim * r * r, m_rim * r * r, 0.5 * m_rim * r * r])
    return TireFEModel(mesh=mesh, rubber=rubber_cards(cards), laminates=laminate_cards(cards, th),
                       rim_mass_kg=m_rim, rim_inertia_kg_m2=inertia, hourglass=hourglass,
                       integration=integration)
