"""Lattice geometry against closed forms and the thesis' Tables 4.2 and 4.3."""

import math

import numpy as np
import pytest

from granwave import LATTICES, InputError, Lattice, sample_positions
from granwave.thesis import TABLE_4_2, TABLE_4_6_LAYER_SPACING, THESIS_LATTICE_PARAMETERS

EXPECTED = {  # Z, ψ, volume per particle / l^d, layer spacing / l
    "square": (4, math.pi / 4, 1.0, 1.0),
    "hexagonal": (6, math.pi / (2 * math.sqrt(3)), math.sqrt(3) / 2, math.sqrt(3) / 2),
    "sc": (6, math.pi / 6, 1.0, 1.0),
    "bcc": (8, math.sqrt(3) * math.pi / 8, 4 / (3 * math.sqrt(3)), 1 / math.sqrt(3)),
    "fcc": (12, math.pi / (3 * math.sqrt(2)), 1 / math.sqrt(2), 1 / math.sqrt(2)),
}


def test_closed_forms(lattice_name):
    lat = Lattice(lattice_name, 1e-3, 2000.0)
    Z, psi, v, h = EXPECTED[lattice_name]
    assert lat.coordination == Z
    assert lat.volume_fraction == pytest.approx(psi, rel=1e-14)
    assert lat.cell_volume == pytest.approx(v * lat.spacing**lat.dim, rel=1e-14)
    assert lat.layer_spacing == pytest.approx(h * lat.spacing, rel=1e-14)
    assert lat.rho_bulk == pytest.approx(psi * 2000.0, rel=1e-14)
    n = lat.normals
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)
    assert np.allclose(n.sum(axis=0), 0.0)  # centrosymmetric
    # contacts are the nearest neighbours: no two normals closer than 60° (touching spheres)
    cos = n @ n.T - 2 * np.eye(len(n))
    assert cos.max() <= 0.5 + 1e-12


@pytest.mark.parametrize("name", list(TABLE_4_2))
def test_thesis_table_4_2(name):
    Z, psi, rho = TABLE_4_2[name]
    lat = Lattice(name, 1e-3, 2000.0)
    assert lat.coordination == Z
    assert lat.volume_fraction == pytest.approx(psi, rel=1e-14)
    assert lat.rho_bulk == pytest.approx(rho, abs=0.006)  # printed to 2 decimals


def test_thesis_table_4_3_masses():
    assert Lattice("square").mass == pytest.approx(THESIS_LATTICE_PARAMETERS["mass_2d"], rel=3e-3)
    assert Lattice("sc").mass == pytest.approx(THESIS_LATTICE_PARAMETERS["mass_3d"], rel=1e-3)
    assert Lattice("square").mass == pytest.approx(2000 * math.pi * 1e-6, rel=1e-14)


def test_thesis_table_4_6_layer_spacing(lattice_name):
    lat = Lattice(lattice_name, 1e-3)
    assert lat.layer_spacing == pytest.approx(TABLE_4_6_LAYER_SPACING[lattice_name] * 1e-3, rel=1e-14)


@pytest.mark.parametrize(
    "name,shape", [("square", (3, 8)), ("hexagonal", (3, 8)), ("sc", (3, 3, 6)), ("bcc", (3, 3, 6)), ("fcc", (3, 3, 6))]
)
def test_sample_has_lattice_neighbours(name, shape):
    """Every interior particle of a sample (periodic sideways) has exactly Z neighbours
    at distance l, along the lattice's contact normals, and none closer."""
    lat = Lattice(name, 1e-3)
    s = sample_positions(lat, shape)
    assert s.n_particles == int(np.prod(shape))
    assert s.positions.shape == (s.n_particles, lat.dim)
    d = s.positions[:, None, :] - s.positions[None, :, :]
    per = s.box[:-1]
    d[..., :-1] -= per * np.round(d[..., :-1] / per)  # sideways minimum image
    r = np.linalg.norm(d, axis=-1)
    np.fill_diagonal(r, np.inf)
    assert r.min() == pytest.approx(lat.spacing, rel=1e-12)
    interior = (s.layer > 0) & (s.layer < shape[-1] - 1)
    counts = np.sum(np.isclose(r, lat.spacing, rtol=1e-9), axis=1)
    assert np.all(counts[interior] == lat.coordination)
    i = np.flatnonzero(interior)[0]
    nb = d[i][np.isclose(r[i], lat.spacing, rtol=1e-9)] / lat.spacing
    # the neighbour directions are exactly the lattice normals
    nrm = -nb
    match = np.abs(nrm @ lat.normals.T - 1) < 1e-9
    assert np.all(match.sum(axis=1) == 1)
    # layers are normal to the last axis at the layer spacing
    assert np.allclose(np.diff(np.unique(np.round(s.positions[:, -1], 12))), lat.layer_spacing)


def test_unknown_lattice_lists_names():
    with pytest.raises(InputError) as e:
        Lattice("hcp")
    for n in LATTICES:
        assert n in str(e.value)
    with pytest.raises(InputError, match="did you mean 'bcc'"):
        Lattice("bbc")


@pytest.mark.parametrize("field,value", [("radius", 0.0), ("radius", -1e-3), ("density", 0.0), ("density", float("nan")), ("radius", float("inf"))])
def test_bad_geometry(field, value):
    with pytest.raises(InputError, match=field):
        Lattice("sc", **{field: value})


def test_bad_sample_shape():
    lat = Lattice("sc")
    with pytest.raises(InputError, match="3 entries"):
        sample_positions(lat, (3, 40))
    with pytest.raises(InputError, match="shape"):
        sample_positions(lat, (3, 0, 40))
    with pytest.raises(InputError, match="layers"):
        sample_positions(lat, (3, 3, 1))
