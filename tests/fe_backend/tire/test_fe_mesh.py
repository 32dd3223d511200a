"""Parametric tire mesh and the HLFS preset: validity, conformity, lug pattern, cards."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from fe_backend.tire.materials import hlfs_material_cards
from fe_backend.tire.mesh import PRESETS, MeshResolution, TireGeometry, build_tire_mesh
from fe_backend.tire.model import hlfs_sidewall_damping, hlfs_tire


@pytest.fixture(scope="module")
def coarse():
    return build_tire_mesh(TireGeometry.hlfs(), "coarse")


def test_hlfs_geometry_comes_from_the_reference_description():
    g = TireGeometry.hlfs()
    assert (g.section_width_m, g.outer_diameter_m, g.rim_diameter_m) == (0.220, 0.840, 0.406)
    assert (g.lug_count, g.lug_length_m, g.lug_width_m, g.lug_depth_m, g.lug_angle_deg) == (
        42, 0.139, 0.025, 0.030, 34)


def test_mesh_is_valid_and_has_the_tire_dimensions(coarse):
    """Every hexahedron has positive volume; the outer diameter is 840 mm; the beads sit on the
    rim diameter (406 mm) at the rim width; the nodes tied to the rim lie within the flange
    height plus the sidewall rubber above the bead seat; every part id of a tire is
    present."""
    from fe_backend.tire.elements import HexSet
    from fe_backend.tire.materials import MooneyRivlin

    hexes = HexSet(coarse.X, coarse.hex_conn, [MooneyRivlin(1e5, 1e5, 0.45, 1000.0)])
    assert hexes.vol0.min() > 0
    # over the lugs, which start 10 mm off the centre line on the curved crown
    assert coarse.info["overall_diameter_m"] == pytest.approx(0.840, abs=1e-4)
    g = coarse.geometry
    rb = np.hypot(coarse.X[coarse.bead_nodes, 0], coarse.X[coarse.bead_nodes, 2])
    assert rb.min() > 0.203 - g.sidewall_rubber_m
    assert rb.max() < 0.203 + g.rim_flange_height_m + g.sidewall_rubber_m
    carcass = np.unique(coarse.tri_conn)
    seat = carcass[np.abs(np.hypot(coarse.X[carcass, 0], coarse.X[carcass, 2]) - 0.203) < 1e-9]
    assert np.all(np.isin(seat, coarse.bead_nodes))
    assert np.abs(np.abs(coarse.X[seat, 1]) - g.rim_width_m / 2).max() < 1e-9
    assert set(np.unique(coarse.hex_part)) == {1, 2, 3, 4, 5}
    assert set(np.unique(coarse.tri_part)) == {6, 7}


def test_carcass_is_a_closed_band_open_only_at_the_beads(coarse):
    """Each carcass edge is shared by exactly two triangles except the bead rings, and the
    triangles are consistently oriented (each interior edge appears once in each direction):
    the cavity is closed by the rim alone and the pressure acts outwards everywhere."""
    t = coarse.tri_conn
    edges = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    key = np.sort(edges, axis=1)
    uniq, counts = np.unique(key, axis=0, return_counts=True)
    single = uniq[counts == 1]
    assert np.all(np.isin(single, coarse.bead_nodes))
    assert set(np.unique(counts)) == {1, 2}
    directed = {tuple(e) for e in edges}
    assert all((b, a) in directed for a, b in uniq[counts == 2])


def test_lug_pattern_has_42_separate_lugs_of_the_given_footprint(coarse):
    """Two rows of 21 lugs: the lug hexahedra form 42 connected groups when connected through
    lug-only nodes, and the meshed footprint is within 15 % of 42 x 139 mm x 25 mm (the
    staircase of cells and the shoulder clip it)."""
    lug = coarse.hex_conn[coarse.hex_part == 1]
    base = np.unique(coarse.hex_conn[coarse.hex_part != 1])
    top = np.setdiff1d(np.unique(lug), base)  # nodes owned by lugs only
    # graph over lug elements: connected when they share a lug-only node
    rows, cols = [], []
    owner = {}
    for e, nodes in enumerate(lug):
        for n in nodes:
            if n in owner:
                rows.append(e)
                cols.append(owner[n])
            else:
                owner[n] = e
    assert len(top) > 0
    g = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(len(lug), len(lug)))
    n_groups, _ = connected_components(g, directed=False)
    assert n_groups == 42
    assert coarse.info["lug_area_meshed_m2"] == pytest.approx(42 * 0.139 * 0.025, rel=0.15)


def test_presets_refine_monotonically():
    sizes = [PRESETS[p] for p in ("coarse", "standard", "fine")]
    assert all(a.n_theta < b.n_theta and a.n_section < b.n_section
               for a, b in zip(sizes, sizes[1:]))


def test_bad_geometry_names_the_field():
    with pytest.raises(ValueError, match="lug_width_m"):
        TireGeometry.hlfs(lug_width_m=-0.01)
    with pytest.raises(ValueError, match="unknown mesh preset"):
        build_tire_mesh(TireGeometry.hlfs(), "huge")


def test_hlfs_cards_are_read_in_si_and_assembled():
    """Table 3-1: tread C10 0.67 MPa, C01 2.46 MPa -> small-strain shear modulus
    2 (C10 + C01) = 6.26 MPa; Table 3-2 sidewall cords 800 MPa at 0 and 90 deg; Table 3-5
    alpha = 51.5 1/s at 193 kPa. The coarse HLFS model holds every part and a rim of 30 kg."""
    cards = hlfs_material_cards()
    assert cards[1]["C10_Pa"] == pytest.approx(0.67e6)
    assert cards[6]["layer2_angle_deg"] == 90.0
    tire = hlfs_tire("coarse")
    assert tire.rubber[1].shear_modulus_Pa == pytest.approx(6.26e6)
    assert hlfs_sidewall_damping(193e3) == 51.5
    assert tire.rim_mass_kg == 30.0
    # the carcass card gives a 0/90 laminate: A11 = A22 (cords both ways), no shear coupling
    A = tire.laminates[6].membrane_stiffness()
    assert A[0, 0] == pytest.approx(A[1, 1]) and abs(A[0, 2]) < 1e-9 * A[0, 0]
    assert 15.0 < tire.tire_mass_kg() < 45.0


@pytest.mark.parametrize("preset", ["coarse", "standard", "fine"])
def test_every_preset_has_two_hexahedron_layers_through_the_rubber(preset):
    """One-point hexahedra with a single layer through a bent band carry bending only through
    their hourglass stiffness (the one-layer coarse tire was 17-26 % too stiff against
    ``standard``); every preset therefore has at least two layers through the rubber and the
    lugs, i.e. nodes at at least three depths through the tread base (15 mm thick)."""
    res = PRESETS[preset]
    assert res.n_rubber >= 2 and res.n_lug >= 2
    if preset != "coarse":
        return
    mesh = build_tire_mesh(TireGeometry.hlfs(), preset)
    assert int(np.sum(mesh.hex_part != 1)) == res.n_theta * res.n_section * res.n_rubber
    # crown section near theta = 0 (the node columns either side of the contact point,
    # |y| small): distinct radii through the base
    near = (np.abs(mesh.X[:, 0]) < 0.02) & (np.abs(mesh.X[:, 1]) < 0.02) & (mesh.X[:, 2] < 0)
    r = np.unique(np.round(-mesh.X[near, 2], 6))
    base = r[r <= 0.420 - 0.030 + 1e-6]
    assert len(base) >= 3
    assert np.diff(base).max() <= 0.015 / 2 + 1e-6


def _structure_example():
    import importlib.util
    import sys
    from pathlib import Path

    path = Path(__file__).resolve().parents[3] / "examples" / "fe_lateral_structure.py"
    spec = importlib.util.spec_from_file_location("fe_lateral_structure_example", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_structure_variants_change_what_they_name_and_the_mass_says_structure_is_missing():
    """The single-change variants of ``examples/fe_lateral_structure.py`` change what they
    name: the 50 mm flange tie ties every section station up to 50 mm above the bead seat
    and none above (the outline mesh puts a station on the flange top); the under tread "as the tread" has the tread card's shear modulus (13.2 x 0.474 =
    6.26 MPa, within 1 %); the 16 mm sidewall rubber doubles the mass of the 8 mm sidewall
    rubber (within 15 %: the carcass line moves inwards by the extra 8 mm). The shipped
    tire's mass (rubber and membranes, rim apart) is 25.3 kg, 32 % below the printed 37.2 kg:
    the unprinted thicknesses hold too little material (asserted: below 0.75 x 37.2)."""
    from fe_backend.tire.calibrate import RigSettings

    ex = _structure_example()
    st = RigSettings()
    base = ex.build_tire(ex.VARIANTS["baseline"], st)
    flange = ex.build_tire(ex.VARIANTS["flange_50mm"], st)
    fm = flange.mesh
    carcass = np.unique(fm.tri_conn)
    height = np.hypot(fm.X[carcass, 0], fm.X[carcass, 2]) - fm.geometry.rim_diameter_m / 2
    tied = np.isin(carcass, fm.bead_nodes)
    assert np.all(tied[height <= 0.05 + 1e-6]) and not np.any(tied[height > 0.05 + 1e-6])
    assert np.any((height > 0.045) & (height <= 0.05 + 1e-6))  # a station at the flange top
    assert len(fm.bead_nodes) > len(base.mesh.bead_nodes)
    ut = ex.build_tire(ex.VARIANTS["under_tread_as_tread"], st)
    assert ut.rubber[2].shear_modulus_Pa == pytest.approx(base.rubber[1].shear_modulus_Pa,
                                                          rel=0.01)
    m0 = base.tire_mass_kg()
    assert m0 < 0.75 * ex.PRINTED_MASS_KG
    sw = base.mass_by_part()
    thick = ex.build_tire(ex.VARIANTS["sidewall_rubber_16mm"], st)
    assert thick.tire_mass_kg() - m0 == pytest.approx(sw["sidewall upper"]
                                                      + sw["sidewall lower"], rel=0.15)


def _band_width_m(mesh, part):
    """Lateral width (m) of the band a rubber part covers: the spread in y of all the nodes of
    its hexahedra (both sides of the section)."""
    conn = mesh.hex_conn[mesh.hex_part == part]
    y = mesh.X[np.unique(conn), 1]
    return float(y.max() - y.min())


def test_outline_meshes_have_the_same_lugs_and_parts_on_every_preset():
    """With lugs meshed on their outline, the presets differ in resolution only: the meshed
    lug area agrees within 5 % between coarse, standard and fine (a staircase of cell
    centres changed it by 12.5 % from coarse to standard), each of the 42 lugs is a block of
    whole cells (the same number of cells per lug), and the under-tread band (part 2) has the
    same width on every preset within 1 mm (it ends on a section station at the tread
    edge)."""
    meshes = [build_tire_mesh(TireGeometry.hlfs(), p) for p in ("coarse", "standard", "fine")]
    assert all(m.info["lug_mesh"] == "outline" for m in meshes)
    areas = np.array([m.info["lug_area_meshed_m2"] for m in meshes])
    assert np.ptp(areas) / areas.mean() < 0.05
    for m in meshes:
        assert m.info["lug_cells"] % 42 == 0
    widths = [_band_width_m(m, 2) for m in meshes]
    assert max(widths) - min(widths) < 1e-3


def test_outline_lugs_refuse_divisions_that_cannot_carry_the_pattern():
    res = MeshResolution(n_theta=48, n_section=12, lug_mesh="outline")
    with pytest.raises(ValueError, match="multiple of lug_count"):
        build_tire_mesh(TireGeometry.hlfs(), res)
    auto = build_tire_mesh(TireGeometry.hlfs(), MeshResolution(n_theta=48, n_section=12))
    assert auto.info["lug_mesh"] == "cell_centres"
    with pytest.raises(ValueError, match="lug_mesh"):
        MeshResolution(n_theta=84, n_section=20, lug_mesh="staircase")
