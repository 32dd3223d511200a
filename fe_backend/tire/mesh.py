"""Parametric mesh of a bias-ply agricultural tire: carcass membrane, rubber hexahedra, lugs.

Axes: ``y`` is the wheel's spin axis (lateral), ``x`` longitudinal, ``z`` vertical (up); a
section point at radius ``r`` and circumferential angle ``theta`` (from the contact point,
positive towards +x) sits at ``(r sin theta, y, -r cos theta)`` relative to the wheel centre.

The section is built on the carcass line, a super-ellipse from bead to bead::

    y = a sgn(cos phi) |cos phi|^(2/n),   r = r_c + b sgn(sin phi) |sin phi|^(2/n)

(``n = shape_exponent``: 2 an ellipse, larger a squarer agricultural section) through the
bead points ``(+-rim_width/2, rim_diameter/2)``, widest at ``section_width/2`` minus the
sidewall rubber, with its crown at ``outer_diameter/2 - lug_depth - tread_base``. The carcass
line carries the membrane triangles (cords; parts 6 sidewall carcass and 7 crown plies) and the
inflation pressure; the rubber (hexahedra) lies outside it, layered along the line's outward
normal with the tread-base thickness in the crown and the sidewall-rubber thickness on the
flanks. Lugs are hexahedra extruded along the normal from cells of the tread surface, so lugs
share nodes with the tread base (conforming). Two rows of ``lug_count / 2`` lugs, offset by
half a pitch, start near the centre line and run outwards (a chevron), each a bar of the given
length and width at the given angle to the lateral axis. On the presets the lugs are meshed on
their outline (``MeshResolution.lug_mesh``): section stations sit on every feature line (lug
start and end, tread and shoulder edges, rim flange top) and the grid is sheared along the lug
angle in the lug band, so each lug is a block of whole cells and every preset has the same
lugs and parts. The older uniform grid (lugs of the cells whose centres fall inside a lug)
made the lugs and the part boundaries move with the resolution: coarse lugs 12.5 % larger in
area than standard's and the under-tread band 22 % wider, and the coarse tire 18 % stiffer
vertically than ``standard`` (selectively integrated lugs, printed cards, 193 kPa, 6 kN).

Part ids are the material ids of the reference study (Table 3-1..3-4): 1 tread (lugs),
2 under tread, 3 shoulder, 4 and 5 sidewall rubber (upper, lower), 6 sidewall carcass,
7 crown plies; the beads (8) are the node set tied to the rim (9), a rigid body.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from .._kernels import fe_hex

__all__ = ["TireGeometry", "MeshResolution", "PRESETS", "TireMesh", "build_tire_mesh",
           "PART_NAMES", "LUG_MESHES"]

#: ``MeshResolution.lug_mesh`` choices: how the lugs and part boundaries are meshed.
LUG_MESHES = ("auto", "outline", "cell_centres")

PART_NAMES = {1: "tread", 2: "under tread", 3: "shoulder", 4: "sidewall upper",
              5: "sidewall lower", 6: "sidewall carcass", 7: "plies", 8: "bead", 9: "rim"}


@dataclass(frozen=True)
class TireGeometry:
    """Dimensions of the tire (m, deg); defaults are the HLFS 220/70B16 (``hlfs_tire.json``)
    where the reference gives them, and stated assumptions where it does not.

    Parameters
    ----------
    section_width_m, outer_diameter_m, rim_diameter_m : float (m)
        From the designation (220 mm, 840 mm, 406 mm = 16 in).
    rim_width_m : float (m), default 0.1778
        Bead spacing: the 7.00 in (W7x16) rim. The study gives no rim width (its Sec. 3.2.2
        "the rim width is 406 mm" is the rim diameter, 16 in); agricultural 70-series tires
        are measured on rims of about 0.8 times the nominal section width (e.g. 320/70 on
        W10, 380/70 on W12, 420/70 on W13), which for 220 mm is the W7 (7.00 in). The earlier
        6.00 in (0.152 m) assumption is 15 % narrower; on the coarse tire it gave a lateral
        stiffness 11 % lower (138 against 155 N/mm at 193 kPa, 5895 N, 400 N) and the same
        vertical stiffness (241.2 against 242.3 N/mm at 103 kPa).
    lug_count, lug_length_m, lug_width_m, lug_depth_m, lug_angle_deg
        Lug pattern: 42 lugs, 139 x 25 x 30 mm at 34 deg to the lateral axis.
    lug_start_m : float (m), default 0.01
        Lateral distance from the centre line at which each lug starts.
    tread_base_m, sidewall_rubber_m : float (m), defaults 0.015, 0.008
        Rubber thickness outside the carcass in the crown and on the flanks (assumed).
    tread_edge_deg, shoulder_edge_deg : float (deg), defaults 30, 55
        Inclination of the carcass line's outward normal from the radial direction at which
        the crown (under tread, tread base thickness, lugs) ends and the shoulder ends; the
        sidewall follows. Lugs cover the crown and the shoulder.
    shape_exponent : float (1), default 3.5
        Super-ellipse exponent of the carcass line (agricultural sections are square).
    rim_flange_height_m : float (m), default 0.025
        Height of the rim flange above the bead seat (about 1 in on agricultural drop-centre
        rims; not given by the study): every section station whose carcass radius is within
        this height of the bead seat (all rubber layers) is tied to the rim with the bead,
        as the bead region (bead bundle, apex, ply turn-ups: far stiffer in bending than the
        membrane flank) lies against the flange under pressure. 0: only the bead station is
        tied. The outline meshes put a section station on the flange top (a feature line);
        the uniform grid ties the stations within the height. On the old 84 x 20 uniform grid
        the 25 mm tie raised the lateral stiffness 11 % (138 -> 153 N/mm), its sidewall share
        22 %.
    """

    section_width_m: float = 0.220
    outer_diameter_m: float = 0.840
    rim_diameter_m: float = 0.406
    rim_width_m: float = 0.1778
    lug_count: int = 42
    lug_length_m: float = 0.139
    lug_width_m: float = 0.025
    lug_depth_m: float = 0.030
    lug_angle_deg: float = 34.0
    lug_start_m: float = 0.01
    tread_base_m: float = 0.015
    sidewall_rubber_m: float = 0.008
    tread_edge_deg: float = 30.0
    shoulder_edge_deg: float = 55.0
    shape_exponent: float = 3.5
    rim_flange_height_m: float = 0.025

    @property
    def lug_root_radius_m(self) -> float:
        """Radius (m) of the tread base's outer surface, where the lugs stand."""
        return self.outer_diameter_m / 2 - self.lug_depth_m

    def __post_init__(self) -> None:
        for name in ("section_width_m", "outer_diameter_m", "rim_diameter_m", "rim_width_m",
                     "lug_length_m", "lug_width_m", "tread_base_m", "sidewall_rubber_m",
                     "tread_edge_deg", "shoulder_edge_deg", "shape_exponent"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"TireGeometry.{name} must be a positive number (m), got {v!r}")
        if not (math.isfinite(self.rim_flange_height_m) and self.rim_flange_height_m >= 0):
            raise ValueError("TireGeometry.rim_flange_height_m must be a number >= 0 (m), got "
                             f"{self.rim_flange_height_m!r}")
        if self.lug_depth_m < 0 or self.lug_count < 0 or self.lug_count % 2:
            raise ValueError("TireGeometry: lug_depth_m must be >= 0 and lug_count an even "
                             f"number >= 0 (two rows), got {self.lug_depth_m}, {self.lug_count}")
        if not self.tread_edge_deg < self.shoulder_edge_deg < 90.0:
            raise ValueError("TireGeometry: need tread_edge_deg < shoulder_edge_deg < 90")
        if self.rim_width_m >= self.section_width_m - 2 * self.sidewall_rubber_m:
            raise ValueError("TireGeometry.rim_width_m must be smaller than the section width "
                             "inside the sidewall rubber")
        crown = self.lug_root_radius_m - self.tread_base_m
        if crown <= self.rim_diameter_m / 2 + 0.02:
            raise ValueError("TireGeometry: outer_diameter_m leaves no section height above the "
                             "rim after the lugs and tread base")

    @classmethod
    def hlfs(cls, **changes) -> "TireGeometry":
        """The HLFS 220/70B16 from ``rigidring/data/hlfs/hlfs_tire.json``."""
        from rigidring.reference import tire_description

        d = tire_description()
        lugs = d["lugs"]
        base = dict(section_width_m=d["section_width_m"], outer_diameter_m=d["outer_diameter_m"],
                    rim_diameter_m=d["rim_diameter_m"], lug_count=int(lugs["count"]),
                    lug_length_m=lugs["length_m"], lug_width_m=lugs["width_m"],
                    lug_depth_m=lugs["depth_m"], lug_angle_deg=lugs["angle_to_lateral_axis_deg"])
        base.update(changes)
        return cls(**base)


@dataclass(frozen=True)
class MeshResolution:
    """Divisions: ``n_theta`` around, ``n_section`` along the carcass line (bead to bead),
    ``n_rubber`` hexahedron layers through the rubber, ``n_lug`` through the lug depth.

    ``lug_mesh`` (see :data:`LUG_MESHES`): ``"outline"`` meshes every lug on its outline and
    puts section stations on the part boundaries, so every resolution has the same lugs and
    parts (needs ``n_theta`` a multiple of ``lug_count``, at least twice it, and enough
    ``n_section`` for the feature lines); ``"cell_centres"`` keeps a uniform grid and makes
    lugs of the cells whose centres fall inside each lug (staircase lugs and part boundaries
    that move with the resolution); ``"auto"`` (default) is ``"outline"`` for a lugged tire
    whose divisions allow it, else ``"cell_centres"`` (the mesh's ``info["lug_mesh"]`` says
    which; a tire without lugs keeps the uniform grid unless ``"outline"`` is asked for)."""

    n_theta: int
    n_section: int
    n_rubber: int = 1
    n_lug: int = 1
    lug_mesh: str = "auto"

    def __post_init__(self) -> None:
        if self.n_theta < 8 or self.n_section < 6 or self.n_rubber < 1 or self.n_lug < 1:
            raise ValueError(f"MeshResolution too coarse: {self} (need n_theta >= 8, "
                             "n_section >= 6, n_rubber >= 1, n_lug >= 1)")
        if self.lug_mesh not in LUG_MESHES:
            raise ValueError(f"MeshResolution.lug_mesh must be one of {LUG_MESHES}, got "
                             f"{self.lug_mesh!r}")


# Every preset has at least two hexahedron layers through the rubber and the lugs: with one
# layer, the one-point (hourglass-controlled) hexahedra carry the bending of the tread band and
# the sidewall only through their hourglass stiffness, and the coarse tire came out 17-26 %
# stiffer vertically than ``standard`` (k_tot 337 against 268 N/mm at 193 kPa, 6 kN). The
# thinner layers halve the stable step (6.3 -> 3.4 us element limit).
# ``coarse`` has 26 section divisions: with the lugs on their outline (printed cards,
# selectively integrated lugs, 193 kPa, 6 kN; slope over 20-100 % of the load / Eq. 6-1 secant,
# N/mm) 84 x 20 gave 375.0 / 305.1, 84 x 26 336.9 / 287.4, 84 x 32 337.6 / 280.0, 84 x 48
# 335.3 / 278.8, 168 x 20 354.2 / 298.6, 168 x 32 (``standard``) 327.7 / 278.9: the section
# divisions, not the circumferential ones, carried the error, and from 26 on the slope is
# converged within 1 % (examples/fe_convergence.py; the slow test
# tests/fe_backend/tire/test_fe_convergence.py).
PRESETS = {
    "coarse": MeshResolution(n_theta=84, n_section=26, n_rubber=2, n_lug=2),
    "standard": MeshResolution(n_theta=168, n_section=32, n_rubber=2, n_lug=2),
    "fine": MeshResolution(n_theta=336, n_section=56, n_rubber=3, n_lug=3),
}


@dataclass
class TireMesh:
    """Node and element arrays of a tire (SI), with part ids (see :data:`PART_NAMES`).

    ``X`` (n, 3) m relative to the wheel centre; ``hex_conn`` (n_hex, 8), ``hex_part``;
    ``tri_conn`` (n_tri, 3) carcass membrane triangles oriented with their normal pointing
    out of the cavity (they are also the pressure faces), ``tri_part``, ``tri_direction``
    (n_tri, 3) meridional axis of each triangle (cord angles are measured from it);
    ``bead_nodes`` tied to the rim; ``surface_nodes`` outer rubber surface (contact);
    ``lug_cells`` number of tread-surface cells under lugs.
    """

    X: np.ndarray
    hex_conn: np.ndarray
    hex_part: np.ndarray
    tri_conn: np.ndarray
    tri_part: np.ndarray
    tri_direction: np.ndarray
    bead_nodes: np.ndarray
    surface_nodes: np.ndarray
    geometry: TireGeometry
    resolution: MeshResolution
    info: dict = field(default_factory=dict)

    @property
    def n_nodes(self) -> int:
        return int(self.X.shape[0])

    def summary(self) -> dict:
        parts = {PART_NAMES[int(p)]: int(np.sum(self.hex_part == p))
                 for p in np.unique(self.hex_part)}
        parts.update({PART_NAMES[int(p)]: int(np.sum(self.tri_part == p))
                      for p in np.unique(self.tri_part)})
        return {"nodes": self.n_nodes, "hexahedra": int(len(self.hex_conn)),
                "membrane_triangles": int(len(self.tri_conn)), "elements_by_part": parts,
                "bead_nodes": int(len(self.bead_nodes)),
                "surface_nodes": int(len(self.surface_nodes)),
                "geometry": asdict(self.geometry), "resolution": asdict(self.resolution),
                **self.info}


def _dense_carcass_line(g: TireGeometry):
    """The carcass line finely sampled from the right bead over the crown to the left bead:
    arc length (m), y, r (m)."""
    e = g.shape_exponent
    a = g.section_width_m / 2 - g.sidewall_rubber_m
    r_crown = g.lug_root_radius_m - g.tread_base_m
    yb, rb = g.rim_width_m / 2, g.rim_diameter_m / 2
    cphi = (yb / a) ** (e / 2)
    phib = math.acos(cphi)  # bead station below the widest point
    sb = math.sin(phib) ** (2 / e)
    b = (r_crown - rb) / (1 + sb)
    rc = r_crown - b
    # phi from the right bead (-phib) over the crown (pi/2) to the left bead (pi + phib)
    phi = np.linspace(-phib, math.pi + phib, 4001)
    c, s = np.cos(phi), np.sin(phi)
    y = a * np.sign(c) * np.abs(c) ** (2 / e)
    r = rc + b * np.sign(s) * np.abs(s) ** (2 / e)
    ds = np.hypot(np.diff(y), np.diff(r))
    arc = np.concatenate([[0.0], np.cumsum(ds)])
    return arc, y, r


def _tangents_normals(s: np.ndarray, y: np.ndarray, r: np.ndarray):
    """Unit tangents (ty, tr) and outward unit normals (ny, nr) of the carcass line sampled at
    arc lengths ``s`` (m). The line runs counter-clockwise (right bead -> crown -> left
    bead), so the outward normal is (tr, -ty)."""
    ty, tr = np.gradient(y, s), np.gradient(r, s)
    tn = np.hypot(ty, tr)
    ty, tr = ty / tn, tr / tn
    return ty, tr, tr, -ty


def _carcass_line(g: TireGeometry, n: int, stations_m: np.ndarray | None = None):
    """Points (y, r) of the carcass line at ``n + 1`` stations (equally spaced in arc length,
    or at the arc lengths ``stations_m``), their outward unit normals and unit tangents, and
    the stations' arc lengths."""
    arc, y, r = _dense_carcass_line(g)
    st = np.linspace(0.0, arc[-1], n + 1) if stations_m is None else stations_m
    ys, rs = np.interp(st, arc, y), np.interp(st, arc, r)
    ty, tr, ny, nr = _tangents_normals(st, ys, rs)
    return ys, rs, ny, nr, ty, tr, st


def _feature_lines(g: TireGeometry) -> dict:
    """Arc lengths (m, from the centre line along the carcass line, one side) of the lines the
    mesh must follow: lug start and end, tread edge, shoulder edge, rim flange top; and the
    half length of the line. The lug's lateral extent is measured on the developed tread
    surface (arc length along the outer surface from the centre line), its end clipped at the
    shoulder edge (lugs cover the crown and the shoulder); and the table ``surface_d_m`` ->
    ``surface_m`` from the carcass-line distance to the developed surface distance."""
    arc, y, r = _dense_carcass_line(g)
    _, _, ny, nr = _tangents_normals(arc, y, r)
    psi = _inclination_deg(ny, nr)
    half = 0.5 * arc[-1]
    side = arc <= half  # the right half, bead to crown: arc from the centre is half - arc
    d = half - arc[side][::-1]  # 0 at the centre line, rising to the bead
    psi_d, r_d = psi[side][::-1], r[side][::-1]
    t = _thickness(g, psi_d)
    ys, rs_ = y[side][::-1] + ny[side][::-1] * t, r_d + nr[side][::-1] * t
    surface = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(ys), np.diff(rs_)))])

    def first_crossing(values, level):
        k = int(np.argmax(values >= level))
        if values[k] < level:
            return None
        if k == 0:
            return 0.0
        return float(np.interp(level, values[k - 1:k + 1], d[k - 1:k + 1]))

    out = {"half_m": half, "tread_edge_m": first_crossing(psi_d, g.tread_edge_deg),
           "shoulder_edge_m": first_crossing(psi_d, g.shoulder_edge_deg),
           "flange_top_m": None, "lug_start_m": None, "lug_end_m": None,
           "surface_d_m": d, "surface_m": surface}
    if g.rim_flange_height_m > 0:
        above = r_d - r_d[-1] - g.rim_flange_height_m  # falls towards the bead
        k = int(np.argmax(above <= 0))
        if above[k] <= 0 and k > 0:
            out["flange_top_m"] = float(np.interp(0.0, above[k - 1:k + 1][::-1],
                                                  d[k - 1:k + 1][::-1]))
    if g.lug_count and g.lug_depth_m > 0:
        shoulder = out["shoulder_edge_m"] if out["shoulder_edge_m"] is not None else half
        end_surface = g.lug_start_m + g.lug_length_m * math.cos(math.radians(g.lug_angle_deg))
        start = float(np.interp(g.lug_start_m, surface, d))
        end = min(float(np.interp(end_surface, surface, d)), shoulder)
        out["lug_start_m"] = start if start > 0 else None
        out["lug_end_m"] = end
        out["lug_end_surface_m"] = float(np.interp(end, d, surface))
    return out


def _allocate(lengths: np.ndarray, n: int, minimum: np.ndarray) -> np.ndarray | None:
    """Integer cell counts for segments of the given lengths summing to ``n``, each at least
    its ``minimum``, as near proportional to length as possible (largest remainder); None if
    the minimums exceed ``n``."""
    if minimum.sum() > n:
        return None
    ideal = lengths / lengths.sum() * n
    counts = np.maximum(np.floor(ideal).astype(np.int64), minimum)
    while counts.sum() > n:  # minimums pushed the total over: take from the largest surplus
        surplus = np.where(counts > minimum, counts - ideal, -np.inf)
        counts[int(np.argmax(surplus))] -= 1
    while counts.sum() < n:
        counts[int(np.argmax(ideal - counts))] += 1
    return counts


def _outline_stations(g: TireGeometry, ns: int, features: dict) -> np.ndarray | None:
    """Arc lengths (m, from the right bead) of ``ns + 1`` section stations with a station on
    every feature line of both halves, cells spread evenly within each segment; None if
    ``ns`` is too small to give every segment a cell."""
    half = features["half_m"]
    marks = sorted({round(v, 12) for k in ("lug_start_m", "lug_end_m", "tread_edge_m",
                                           "shoulder_edge_m", "flange_top_m")
                    if (v := features.get(k)) is not None and 0 < v < half})
    edges = np.array([0.0, *marks, half])  # half line: centre ... bead
    lengths = np.diff(edges)
    # the first segment is the central strip (both halves): 2 h0 - (ns % 2) cells
    n_half = (ns + 1) // 2
    counts = _allocate(lengths, n_half, np.ones(len(lengths), dtype=np.int64))
    if counts is None:
        return None
    central = 2 * counts[0] - ns % 2
    right = [np.linspace(edges[k + 1], edges[k], counts[k] + 1)[:-1]
             for k in range(len(lengths) - 1, 0, -1)]  # from the bead towards the centre
    strip = np.linspace(edges[1], -edges[1], central + 1)
    d = np.concatenate([*right, strip, *[-x[::-1] for x in right[::-1]]])
    return half - d


def _outline_angles(g: TireGeometry, nt: int) -> tuple[np.ndarray | None, int]:
    """Circumferential node angles (rad, before the lug shear) with grid lines on the edges of
    every lug of both rows: per pitch the right row's lug, a gap, the left row's lug, a gap;
    and the number of cells across a lug; ``(None, 0)`` if ``nt`` is not a multiple of
    ``lug_count`` of at least twice it, or the lug is wider than half a pitch."""
    per_row = g.lug_count // 2
    if nt % g.lug_count or nt < 2 * g.lug_count:
        return None, 0
    pitch = 2 * np.pi / per_row
    r_out = g.lug_root_radius_m
    lug = g.lug_width_m / math.cos(math.radians(g.lug_angle_deg)) / r_out  # rad, along arc
    if not 0 < lug < pitch / 2:
        return None, 0
    half_cells = nt // g.lug_count  # cells per half pitch
    n_lug = int(min(max(round(half_cells * lug / (pitch / 2)), 1), half_cells - 1))
    lug_part = np.linspace(-lug / 2, lug / 2, n_lug + 1)[:-1]
    gap_part = np.linspace(lug / 2, pitch / 2 - lug / 2, half_cells - n_lug + 1)[:-1]
    half_pitch = np.concatenate([lug_part, gap_part])
    per_pitch = np.concatenate([half_pitch, half_pitch + pitch / 2])
    return (np.arange(per_row)[:, None] * pitch + per_pitch[None, :]).ravel(), n_lug


def _inclination_deg(ny: np.ndarray, nr: np.ndarray) -> np.ndarray:
    """Angle (deg) of the outward normal from the radial direction (0 at the crown, 90 at the
    widest point of the flank, above 90 below it)."""
    return np.degrees(np.arctan2(np.abs(ny), nr))


def _thickness(g: TireGeometry, psi_deg: np.ndarray) -> np.ndarray:
    """Rubber thickness outside the carcass (m): tread base in the crown, blending over the
    shoulder to the sidewall rubber on the flanks."""
    w = np.clip((psi_deg - g.tread_edge_deg) / (g.shoulder_edge_deg - g.tread_edge_deg), 0, 1)
    blend = 0.5 * (1 + np.cos(np.pi * w))
    return g.sidewall_rubber_m + (g.tread_base_m - g.sidewall_rubber_m) * blend


def _outline_grid(g: TireGeometry, res: MeshResolution) -> dict | None:
    """Section stations, node and cell angles and lug cells of a mesh with the lugs on their
    outline (``res.lug_mesh`` ``"outline"``, or ``"auto"`` where the divisions allow it);
    None for the uniform ``"cell_centres"`` grid.

    The grid is sheared in the lug band: every node of section station ``j`` turns by
    ``tan(lug angle) (s_j - lug start) / r_out`` (``s_j`` the station's developed distance
    from the centre line on the tread surface, clipped to the lug's extent), so the lines of
    constant circumferential index run along the lugs of both rows (the rows mirror each other:
    a chevron). A lug is then a block of whole cells: its long edges on grid lines, its width
    (``lug_width / cos(angle)`` along the arc at ``r_out``) and lateral extent exact, its ends
    along the circumference instead of square to its axis (the same area)."""
    has_lugs = bool(g.lug_count and g.lug_depth_m > 0)
    if res.lug_mesh == "cell_centres" or (res.lug_mesh == "auto" and not has_lugs):
        return None
    features = _feature_lines(g)
    stations = _outline_stations(g, res.n_section, features)
    angles, n_lug = _outline_angles(g, res.n_theta) if has_lugs else (
        2 * np.pi * np.arange(res.n_theta) / res.n_theta, 0)
    if stations is None or angles is None:
        if res.lug_mesh == "outline":
            raise ValueError(
                f"MeshResolution {res}: lug_mesh='outline' needs n_theta a multiple of "
                f"lug_count ({g.lug_count}) and at least {2 * g.lug_count}, and n_section "
                "large enough for a cell between every pair of feature lines (lug start and "
                "end, tread and shoulder edges, rim flange top); use lug_mesh='cell_centres' "
                "or finer divisions")
        return None
    nt, ns = res.n_theta, res.n_section
    half = features["half_m"]
    d = half - stations  # signed distance from the centre line along the carcass line (m)
    offset = np.zeros(ns + 1)
    lug_cells = np.zeros((nt, ns), dtype=bool)
    if has_lugs:
        r_out = g.lug_root_radius_m
        s = np.interp(np.abs(d), features["surface_d_m"], features["surface_m"])
        s0, s1 = g.lug_start_m, features["lug_end_surface_m"]
        offset = math.tan(math.radians(g.lug_angle_deg)) * np.clip(s - s0, 0.0, s1 - s0) / r_out
        start = features["lug_start_m"] or 0.0
        dc = 0.5 * (d[:-1] + d[1:])
        tol = 1e-9
        right = (dc > start + tol) & (dc < features["lug_end_m"] - tol)
        left = (dc < -start - tol) & (dc > -features["lug_end_m"] + tol)
        half_cells = nt // g.lug_count
        phase = np.arange(nt) % (2 * half_cells)
        lug_cells[:, right] = (phase < n_lug)[:, None]
        lug_cells[:, left] = ((phase >= half_cells) & (phase < half_cells + n_lug))[:, None]
    node_theta = angles[:, None] + offset[None, :]
    ext = np.concatenate([node_theta, node_theta[:1] + 2 * np.pi], axis=0)
    cell_theta = 0.25 * (ext[:-1, :-1] + ext[1:, :-1] + ext[:-1, 1:] + ext[1:, 1:])
    return {"stations_m": stations, "node_theta": node_theta, "cell_theta": cell_theta,
            "lug_cells": lug_cells}


def build_tire_mesh(geometry: TireGeometry | None = None,
                    resolution: MeshResolution | str = "coarse") -> TireMesh:
    """Mesh a tire from its dimensions and lug pattern.

    Parameters
    ----------
    geometry : TireGeometry, default ``TireGeometry.hlfs()``
    resolution : MeshResolution or one of ``"coarse"``, ``"standard"``, ``"fine"``

    Returns
    -------
    TireMesh
    """
    g = geometry if geometry is not None else TireGeometry.hlfs()
    if isinstance(resolution, str):
        if resolution not in PRESETS:
            raise ValueError(f"unknown mesh preset {resolution!r}; expected one of "
                             f"{sorted(PRESETS)}")
        resolution = PRESETS[resolution]
    res = resolution
    nt, ns, nr = res.n_theta, res.n_section, res.n_rubber
    outline = _outline_grid(g, res)
    if outline is None:
        ys, rs, ny, nrm, ty, tr, st = _carcass_line(g, ns)
        theta = 2 * np.pi * np.arange(nt) / nt
        node_theta = np.repeat(theta[:, None], ns + 1, axis=1)
        cell_theta = np.repeat((theta + np.pi / nt)[:, None], ns, axis=1)
    else:
        ys, rs, ny, nrm, ty, tr, st = _carcass_line(g, ns, outline["stations_m"])
        node_theta = outline["node_theta"]
        cell_theta = outline["cell_theta"]
    psi = _inclination_deg(ny, nrm)
    thick = _thickness(g, psi)

    def place(r, y, th):
        return np.stack([r * np.sin(th), y * np.ones_like(th), -r * np.cos(th)], axis=-1)

    # rubber grid nodes: (i theta, j section, k layer)
    k = np.arange(nr + 1) / nr
    Ysec = ys[None, :] + ny[None, :] * thick[None, :] * k[:, None]  # (nr+1, ns+1)
    Rsec = rs[None, :] + nrm[None, :] * thick[None, :] * k[:, None]
    TH = node_theta[:, None, :]
    base = place(Rsec[None, :, :], Ysec[None, :, :], TH)  # (nt, nr+1, ns+1, 3)
    X = [base.reshape(-1, 3)]
    idx = np.arange(nt * (nr + 1) * (ns + 1)).reshape(nt, nr + 1, ns + 1)
    n_base = idx.size

    hexes, parts = [], []
    # section coordinate of element centres decides the part
    psim = 0.5 * (psi[:-1] + psi[1:])
    crown = psim < g.tread_edge_deg
    shoulder = (~crown) & (psim < g.shoulder_edge_deg)
    sec_part = np.where(crown, 2, np.where(shoulder, 3, np.where(psim < 90.0, 4, 5)))
    for i in range(nt):
        i1 = (i + 1) % nt
        for kk in range(nr):
            for j in range(ns):
                hexes.append([idx[i, kk, j], idx[i1, kk, j], idx[i1, kk, j + 1], idx[i, kk, j + 1],
                              idx[i, kk + 1, j], idx[i1, kk + 1, j], idx[i1, kk + 1, j + 1],
                              idx[i, kk + 1, j + 1]])
                parts.append(sec_part[j])

    # lugs: cells (i, j) of the outer tread surface under a lug footprint
    lug_cells = np.zeros((nt, ns), dtype=bool)
    r_out = g.lug_root_radius_m
    if outline is not None:
        lug_cells = outline["lug_cells"]
    elif g.lug_count and g.lug_depth_m > 0:
        per_row = g.lug_count // 2
        pitch = 2 * np.pi / per_row
        al = math.radians(g.lug_angle_deg)
        u = np.array([math.cos(al), math.sin(al)])  # lug axis in (lateral, arc) development
        # outer surface cell centres (lateral y, arc = r_out * theta)
        yc = 0.5 * (Ysec[-1, :-1] + Ysec[-1, 1:])
        thc = theta + np.pi / nt
        on_tread = psim < g.shoulder_edge_deg
        for side, offset in ((1.0, 0.0), (-1.0, 0.5)):
            for m in range(per_row):
                th0 = (m + offset) * pitch
                dy = side * yc[None, :] - g.lug_start_m  # lateral from the lug start
                darc = r_out * (((thc[:, None] - th0) + np.pi) % (2 * np.pi) - np.pi)
                along = dy * u[0] + darc * u[1]
                across = -dy * u[1] + darc * u[0]
                inside = ((along >= 0) & (along <= g.lug_length_m)
                          & (np.abs(across) <= g.lug_width_m / 2) & on_tread[None, :])
                lug_cells |= inside
    if lug_cells.any():
        nl = res.n_lug
        # lug nodes above the outer surface nodes used by lug cells
        used = np.zeros((nt, ns + 1), dtype=bool)
        ii, jj = np.nonzero(lug_cells)
        for di in (0, 1):
            for dj in (0, 1):
                used[(ii + di) % nt, jj + dj] = True
        ui, uj = np.nonzero(used)
        lug_idx = -np.ones((nl + 1, nt, ns + 1), dtype=np.int64)
        lug_idx[0] = idx[:, nr, :]
        nxt = n_base
        pts = []
        top = base[:, nr, :, :]  # (nt, ns+1, 3)
        # outward direction of the tread surface: along the section normal, rotated to theta
        nvec = place(nrm[None, :], ny[None, :], node_theta) - place(
            np.zeros_like(nrm)[None, :], np.zeros_like(ny)[None, :], node_theta)
        for layer in range(1, nl + 1):
            h = g.lug_depth_m * layer / nl
            p = top[ui, uj] + h * nvec[ui, uj]
            lug_idx[layer, ui, uj] = nxt + np.arange(len(ui))
            nxt += len(ui)
            pts.append(p)
        X.extend(pts)
        for i, j in zip(ii, jj):
            i1 = (i + 1) % nt
            for layer in range(nl):
                L0, L1 = lug_idx[layer], lug_idx[layer + 1]
                hexes.append([L0[i, j], L0[i1, j], L0[i1, j + 1], L0[i, j + 1],
                              L1[i, j], L1[i1, j], L1[i1, j + 1], L1[i, j + 1]])
                parts.append(1)
    X = np.concatenate(X, axis=0)
    hex_conn = np.array(hexes, dtype=np.int64)
    hex_part = np.array(parts, dtype=np.int64)
    # orient every hexahedron with positive volume
    B = np.empty((len(hex_conn), 8, 3))
    vol = np.empty(len(hex_conn))
    gam = np.empty((len(hex_conn), 4, 8))
    fe_hex.hex_reference_geometry(X, hex_conn, fe_hex.HEX_SIGNS, fe_hex.HEX_HOURGLASS, B, vol,
                                  gam)
    neg = vol < 0
    hex_conn[neg] = hex_conn[neg][:, [4, 5, 6, 7, 0, 1, 2, 3]]

    # carcass membrane triangles on layer 0, oriented with normal out of the cavity
    tris, tparts, tdir = [], [], []
    memb_part = np.where(psim < g.shoulder_edge_deg, 7, 6)
    for i in range(nt):
        i1 = (i + 1) % nt
        for j in range(ns):
            a0, a1, b0, b1 = idx[i, 0, j], idx[i1, 0, j], idx[i, 0, j + 1], idx[i1, 0, j + 1]
            pair = ([a0, a1, b1], [a0, b1, b0]) if (i + j) % 2 else ([a0, a1, b0], [a1, b1, b0])
            for t in pair:
                tris.append(t)
                tparts.append(memb_part[j])
                thm = cell_theta[i, j]
                ym_, rm_ = 0.5 * (ty[j] + ty[j + 1]), 0.5 * (tr[j] + tr[j + 1])
                tdir.append([rm_ * math.sin(thm), ym_, -rm_ * math.cos(thm)])
    tri_conn = np.array(tris, dtype=np.int64)
    nvec = np.cross(X[tri_conn[:, 1]] - X[tri_conn[:, 0]], X[tri_conn[:, 2]] - X[tri_conn[:, 0]])
    cen = X[tri_conn].mean(axis=1)
    # outward from the cavity = away from the carcass-line centre of the section
    jmid = np.array([j for i in range(nt) for j in range(ns) for _ in range(2)])
    out = place(nrm[jmid], ny[jmid], np.arctan2(cen[:, 0], -cen[:, 2])) - place(
        np.zeros(len(jmid)), np.zeros(len(jmid)), np.arctan2(cen[:, 0], -cen[:, 2]))
    flip = np.einsum("ij,ij->i", nvec, out) < 0
    tri_conn[flip] = tri_conn[flip][:, [0, 2, 1]]

    # the bead stations, and the stations of the lower sidewall against the rim flange
    seat = np.nonzero(rs - rs[0] <= g.rim_flange_height_m + 1e-9)[0]
    seat = seat[(seat < ns // 2) | (seat > ns - ns // 2)]
    seat = np.union1d(seat, [0, ns])
    bead_nodes = np.unique(idx[:, :, seat].ravel())
    # outer surface: nodes of hexahedron faces used once, minus the carcass layer
    faces = hex_conn[:, [[0, 1, 2, 3], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6],
                         [3, 0, 4, 7]]].reshape(-1, 4)
    key = np.sort(faces, axis=1)
    _, inv, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    boundary = faces[counts[inv.ravel()] == 1]
    surf = np.unique(boundary)
    carcass_layer = idx[:, 0, :].ravel()
    surf = np.setdiff1d(surf, np.concatenate([carcass_layer, bead_nodes]))
    r_all = np.hypot(X[:, 0], X[:, 2])
    lug_area = 0.0
    if len(hex_part) and np.any(hex_part == 1):
        top = hex_conn[hex_part == 1]
        # base face (nodes 0-3) of each lug cell: area of the quad by its two triangles
        q = X[top[:, :4]]
        lug_area = float(0.5 * np.sum(np.linalg.norm(np.cross(q[:, 2] - q[:, 0],
                                                               q[:, 3] - q[:, 1]), axis=1))
                         / res.n_lug)
    info = {"lug_mesh": "cell_centres" if outline is None else "outline",
            "lug_cells": int(lug_cells.sum()), "lug_area_meshed_m2": lug_area,
            "overall_width_m": float(X[:, 1].max() - X[:, 1].min()),
            "overall_diameter_m": float(2 * r_all.max()),
            "lug_footprint_m2": float(g.lug_count * g.lug_length_m * g.lug_width_m),
            "carcass_line_length_m": float(st[-1])}
    return TireMesh(X=X, hex_conn=hex_conn, hex_part=hex_part, tri_conn=tri_conn,
                    tri_part=np.array(tparts, dtype=np.int64),
                    tri_direction=np.array(tdir, dtype=np.float64), bead_nodes=bead_nodes,
                    surface_nodes=surf, geometry=g, resolution=res, info=info)
