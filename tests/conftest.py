"""Shared fixtures: the thesis lattices (Table 4.3 parameters)."""

import pytest

from granwave import LATTICES, Lattice, LinearSpring, confine


@pytest.fixture(params=list(LATTICES))
def lattice_name(request):
    return request.param


def thesis_state(name, law=None, **load):
    """(lattice, contact state) with r = 1 mm, ρ = 2000 kg/m³, k = 1e5 N/m."""
    return confine(Lattice(name, 1e-3, 2000.0), law or LinearSpring(1e5), **load)
