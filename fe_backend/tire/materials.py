"""Material cards of the FE tire: Mooney-Rivlin rubber and layered fibre-reinforced membranes.

SI inside: Pa, kg/m^3, m, rad. The printed cards of the reference study (Table 3-1..3-4, MPa and
ton/mm^3) are converted when read (:func:`hlfs_material_cards`).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field

import numpy as np

from rigidring.errors import DataFileError
from rigidring.params import ParameterError

__all__ = [
    "MooneyRivlin",
    "IsotropicSheet",
    "FibreLayer",
    "Laminate",
    "transformed_stiffness",
    "hlfs_material_cards",
    "CARD_PARAMETERS",
    "adjust_cards",
]


def _positive(name: str, value: float, *, allow_zero: bool = False) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise ParameterError(f"{name} must be a finite number, got {value!r}")
    if value < 0 or (value == 0 and not allow_zero):
        raise ParameterError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {value!r}")


@dataclass(frozen=True)
class MooneyRivlin:
    """Nearly incompressible Mooney-Rivlin rubber, ``W = C10 (I1b-3) + C01 (I2b-3) + K/2 (J-1)^2``.

    Parameters
    ----------
    C10_Pa, C01_Pa : float (Pa)
        Mooney-Rivlin constants (printed in MPa in Table 3-1).
    poisson : float (1)
        Small-strain Poisson ratio, ``0 < nu < 0.5``; gives the bulk modulus ``K``.
    density_kg_m3 : float (kg/m^3)
    name : str
    """

    C10_Pa: float
    C01_Pa: float
    poisson: float
    density_kg_m3: float
    name: str = ""

    def __post_init__(self) -> None:
        _positive("C10_Pa", self.C10_Pa, allow_zero=True)
        _positive("C01_Pa", self.C01_Pa, allow_zero=True)
        _positive("density_kg_m3", self.density_kg_m3)
        if self.C10_Pa + self.C01_Pa <= 0:
            raise ParameterError("C10_Pa + C01_Pa must be > 0 (shear modulus 2 (C10 + C01))")
        if not (0.0 < self.poisson < 0.5):
            raise ParameterError(f"poisson must be in (0, 0.5), got {self.poisson!r}")

    @property
    def shear_modulus_Pa(self) -> float:
        """Small-strain shear modulus ``mu = 2 (C10 + C01)`` (Pa)."""
        return 2.0 * (self.C10_Pa + self.C01_Pa)

    @property
    def bulk_modulus_Pa(self) -> float:
        """``K = 2 mu (1 + nu) / (3 (1 - 2 nu))`` (Pa)."""
        nu = self.poisson
        return 2.0 * self.shear_modulus_Pa * (1.0 + nu) / (3.0 * (1.0 - 2.0 * nu))

    @property
    def wave_speed_m_per_s(self) -> float:
        """Dilatational wave speed ``sqrt((K + 4 mu / 3) / rho)`` (m/s)."""
        return math.sqrt((self.bulk_modulus_Pa + 4.0 / 3.0 * self.shear_modulus_Pa)
                         / self.density_kg_m3)


@dataclass(frozen=True)
class IsotropicSheet:
    """Isotropic parent sheet of a layered membrane: ``E_Pa`` (Pa), ``poisson`` (1),
    ``thickness_m`` (m)."""

    E_Pa: float
    poisson: float
    thickness_m: float

    def __post_init__(self) -> None:
        _positive("E_Pa", self.E_Pa, allow_zero=True)
        _positive("thickness_m", self.thickness_m)
        if not (-1.0 < self.poisson < 0.5):
            raise ParameterError(f"poisson must be in (-1, 0.5), got {self.poisson!r}")

    def stiffness(self) -> np.ndarray:
        """Plane-stress reduced stiffness ``Q`` (3, 3) (Pa), Voigt ``[11, 22, 12]``."""
        E, nu = self.E_Pa, self.poisson
        c = E / (1.0 - nu * nu)
        return np.array([[c, c * nu, 0.0], [c * nu, c, 0.0], [0.0, 0.0, E / (2 * (1 + nu))]])


@dataclass(frozen=True)
class FibreLayer:
    """Cord layer: modulus ``E_Pa`` (Pa) along the cords, in-plane shear modulus ``G_Pa`` (Pa),
    no transverse stiffness (the matrix is carried by the parent sheet), cords at
    ``angle_deg`` (degrees) from the element's axis 1, thickness ``thickness_m`` (m)."""

    E_Pa: float
    G_Pa: float
    angle_deg: float
    thickness_m: float

    def __post_init__(self) -> None:
        _positive("E_Pa", self.E_Pa, allow_zero=True)
        _positive("G_Pa", self.G_Pa, allow_zero=True)
        _positive("thickness_m", self.thickness_m)

    def stiffness(self) -> np.ndarray:
        """Reduced stiffness ``Q`` (3, 3) (Pa) in the element frame."""
        Q = np.array([[self.E_Pa, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, self.G_Pa]])
        return transformed_stiffness(Q, math.radians(self.angle_deg))


def transformed_stiffness(Q: np.ndarray, theta_rad: float) -> np.ndarray:
    """Reduced stiffness of a layer whose axis 1 is at ``theta_rad`` from the element axis 1.

    References
    ----------
    Jones, R. M. (1999). Mechanics of Composite Materials, eq. (2.85).
    """
    c, s = math.cos(theta_rad), math.sin(theta_rad)
    Q11, Q12, Q22, Q66 = Q[0, 0], Q[0, 1], Q[1, 1], Q[2, 2]
    c2, s2 = c * c, s * s
    q = np.empty((3, 3))
    q[0, 0] = Q11 * c2 * c2 + 2 * (Q12 + 2 * Q66) * s2 * c2 + Q22 * s2 * s2
    q[0, 1] = (Q11 + Q22 - 4 * Q66) * s2 * c2 + Q12 * (s2 * s2 + c2 * c2)
    q[1, 1] = Q11 * s2 * s2 + 2 * (Q12 + 2 * Q66) * s2 * c2 + Q22 * c2 * c2
    q[0, 2] = (Q11 - Q12 - 2 * Q66) * s * c2 * c + (Q12 - Q22 + 2 * Q66) * s2 * s * c
    q[1, 2] = (Q11 - Q12 - 2 * Q66) * s2 * s * c + (Q12 - Q22 + 2 * Q66) * s * c2 * c
    q[2, 2] = (Q11 + Q22 - 2 * Q12 - 2 * Q66) * s2 * c2 + Q66 * (s2 * s2 + c2 * c2)
    q[1, 0], q[2, 0], q[2, 1] = q[0, 1], q[0, 2], q[1, 2]
    return q


@dataclass(frozen=True)
class Laminate:
    """A layered membrane: a stack of sheets and cord layers with one density.

    Parameters
    ----------
    layers : tuple of IsotropicSheet | FibreLayer
    density_kg_m3 : float (kg/m^3)
        Density of the whole stack.
    name : str
    """

    layers: tuple = field(default_factory=tuple)
    density_kg_m3: float = 1000.0
    name: str = ""

    def __post_init__(self) -> None:
        if len(self.layers) == 0:
            raise ParameterError("a Laminate needs at least one layer")
        _positive("density_kg_m3", self.density_kg_m3)

    @property
    def thickness_m(self) -> float:
        return float(sum(layer.thickness_m for layer in self.layers))

    @property
    def areal_density_kg_m2(self) -> float:
        return self.density_kg_m3 * self.thickness_m

    def membrane_stiffness(self) -> np.ndarray:
        """``A = sum_k t_k Q_k`` (3, 3) (N/m) of classical lamination theory."""
        return sum(layer.thickness_m * layer.stiffness() for layer in self.layers)

    def wave_speed_m_per_s(self) -> float:
        """Fastest in-plane wave speed ``sqrt(lambda_max(A) / (rho t))`` (m/s)."""
        lam = float(np.linalg.eigvalsh(self.membrane_stiffness()).max())
        return math.sqrt(max(lam, 0.0) / self.areal_density_kg_m2)


_MPA = 1.0e6


def hlfs_material_cards(path=None) -> dict[int, dict]:
    """The printed material cards of the reference study (Tables 3-1..3-4) in SI.

    Read from the package copy ``rigidring/data/hlfs/hlfs_tire_materials.csv`` (through
    :func:`rigidring.reference.data_path`) unless ``path`` is given. Returns
    ``{material_id: {"component": str, "model": str, "density_kg_m3": float, ...}}`` with the
    Mooney-Rivlin constants ``C10_Pa``, ``C01_Pa``, ``poisson`` for the rubber cards and
    ``parent_E_Pa``, ``parent_poisson``, ``layer{1,2}_{E,G}_Pa``, ``layer{1,2}_angle_deg`` for
    the membrane cards, ``E_Pa`` for the bead and rim. Empty cells are omitted.

    Raises
    ------
    DataFileError
        A cell that should be a number is not one (names row and column).
    """
    if path is None:
        from rigidring.reference import data_path

        path = data_path("hlfs_tire_materials.csv")
    cards: dict[int, dict] = {}
    numeric = {
        "density_kg_m3": ("density_kg_m3", 1.0),
        "C10_MPa": ("C10_Pa", _MPA), "C01_MPa": ("C01_Pa", _MPA), "poisson": ("poisson", 1.0),
        "parent_E_MPa": ("parent_E_Pa", _MPA), "parent_poisson": ("parent_poisson", 1.0),
        "layer1_E_MPa": ("layer1_E_Pa", _MPA), "layer1_G_MPa": ("layer1_G_Pa", _MPA),
        "layer1_fibre_angle_deg": ("layer1_angle_deg", 1.0),
        "layer2_E_MPa": ("layer2_E_Pa", _MPA), "layer2_G_MPa": ("layer2_G_Pa", _MPA),
        "layer2_fibre_angle_deg": ("layer2_angle_deg", 1.0),
        "E_GPa": ("E_Pa", 1.0e9), "yield_MPa": ("yield_Pa", _MPA),
    }
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        missing = {"component", "material_id", "material_model"} - set(reader.fieldnames or ())
        if missing:
            raise DataFileError(path, f"missing columns {sorted(missing)}", row=1)
        for rownum, row in enumerate(reader, start=2):
            try:
                mid = int(row["material_id"])
            except ValueError:
                raise DataFileError(path, f"material_id must be an integer, got "
                                    f"{row['material_id']!r}", row=rownum,
                                    column="material_id") from None
            card = {"component": row["component"], "model": row["material_model"],
                    "element_kind": row.get("element_kind", "")}
            for column, (key, factor) in numeric.items():
                text = (row.get(column) or "").strip()
                if text == "":
                    continue
                try:
                    card[key] = float(text) * factor
                except ValueError:
                    raise DataFileError(path, f"expected a number, got {text!r}", row=rownum,
                                        column=column) from None
            cards[mid] = card
    return cards


#: Physically meaningful adjustments of the printed cards that a calibration may make:
#: name -> (unit token, meaning). See :func:`adjust_cards`.
CARD_PARAMETERS = {
    "carcass_crown_angle_deg": (
        "deg", "crown angle of the carcass cords (card 6, also under the crown), measured from "
        "the circumferential direction as tire makers give it; the two cord layers lie at "
        "+(90 - angle) and -(90 - angle) deg from the meridian (a balanced bias-ply pair). "
        "Absent: the printed 0/90 deg layers (Table 3-2), which carry no in-plane shear"),
    "carcass_cord_modulus_scale": (
        "1", "factor on the cord modulus E of both card-6 layers (printed 800 MPa)"),
    "carcass_parent_modulus_scale": (
        "1", "factor on the parent-sheet modulus of card 6 (printed 800 MPa)"),
    "tread_rubber_modulus_scale": (
        "1", "factor on C10 and C01 of the tread, under tread and shoulder (cards 1-3)"),
    "under_tread_modulus_scale": (
        "1", "factor on C10 and C01 of the under tread alone (card 2, printed shear modulus "
        "0.47 MPa, 13 times softer than the tread compound, density 596 kg/m^3 in Table 3-1 "
        "against 1224 in the text: a suspect card); multiplies with the tread factor"),
    "carcass_thickness_scale": (
        "1", "factor on the thicknesses of the card-6 carcass stack (parent sheet and both "
        "cord layers; not printed, assumed 1 mm each: fe_backend.tire.model."
        "MembraneThickness): the carcass membrane's stiffness and mass per area scale with "
        "it (under the crown the belt plies of card 7 are unchanged)"),
    "flank_carcass_thickness_scale": (
        "1", "factor on the card-6 carcass stack's thicknesses in the flank alone (part 6, "
        "bead to shoulder; on top of carcass_thickness_scale): the ply turn-ups, chafers and "
        "bead fillers that a bias-ply flank carries beside the carcass plies, which the "
        "crown does not (the carcass under the crown is unchanged)"),
    "sidewall_rubber_modulus_scale": (
        "1", "factor on C10 and C01 of the sidewall rubber (cards 4, 5)"),
    "lug_rubber_modulus_scale": (
        "1", "factor on C10 and C01 of the lugs alone (card 1, printed shear modulus 6.26 MPa, "
        "about three times a typical lug compound's); multiplies with the tread factor. "
        "Separates the lugs, which carry the vertical load on rigid ground, from the crown "
        "band (under tread, shoulder) that carries the lateral load into the sidewall"),
}


def adjust_cards(cards: dict, parameters: dict) -> dict:
    """A copy of the material ``cards`` (:func:`hlfs_material_cards` form) with the
    adjustments ``parameters`` ({name in :data:`CARD_PARAMETERS`: value}) applied.

    Raises
    ------
    ParameterError
        An unknown name, a scale that is not a positive number, a crown angle outside
        (0, 90) deg.
    """
    out = {k: dict(v) for k, v in cards.items()}
    for name, value in parameters.items():
        if name not in CARD_PARAMETERS:
            raise ParameterError(f"unknown card adjustment {name!r}; expected one of "
                                 f"{sorted(CARD_PARAMETERS)}")
        if name == "carcass_crown_angle_deg":
            v = float(value)
            if not (math.isfinite(v) and 0.0 < v < 90.0):
                raise ParameterError(f"carcass_crown_angle_deg must be in (0, 90) deg, got "
                                     f"{value!r}")
            out[6]["layer1_angle_deg"] = 90.0 - v
            out[6]["layer2_angle_deg"] = -(90.0 - v)
            continue
        _positive(name, float(value))
        f = float(value)
        if name == "carcass_cord_modulus_scale":
            out[6]["layer1_E_Pa"] *= f
            out[6]["layer2_E_Pa"] *= f
        elif name == "carcass_parent_modulus_scale":
            out[6]["parent_E_Pa"] *= f
        elif name == "carcass_thickness_scale":
            out[6]["thickness_scale"] = out[6].get("thickness_scale", 1.0) * f
        elif name == "flank_carcass_thickness_scale":
            out[6]["flank_thickness_scale"] = out[6].get("flank_thickness_scale", 1.0) * f
        elif name in ("under_tread_modulus_scale", "lug_rubber_modulus_scale"):
            pid = 2 if name == "under_tread_modulus_scale" else 1
            out[pid]["C10_Pa"] *= f
            out[pid]["C01_Pa"] *= f
        else:
            for pid in ((1, 2, 3) if name == "tread_rubber_modulus_scale" else (4, 5)):
                out[pid]["C10_Pa"] *= f
                out[pid]["C01_Pa"] *= f
    return out
