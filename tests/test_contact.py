"""Contact laws: Hertz–Mindlin tangent stiffnesses, confinement, input checks."""

import math

import pytest

from granwave import HertzMindlin, Hooke, InputError, Lattice, LinearSpring, confine


def test_hertz_tangent_stiffness_is_derivative_of_force():
    law = HertzMindlin(59e9, 0.2)
    r, d = 0.45e-3, 2e-7
    st = law.state_at_overlap(d, r)
    h = d * 1e-6
    dfdd = (law.force(d + h, r) - law.force(d - h, r)) / (2 * h)
    assert st.k_n == pytest.approx(dfdd, rel=1e-9)
    assert st.force == pytest.approx(law.force(d, r), rel=1e-15)


def test_hertz_duffy_mindlin_forms():
    """k_n = 2Ga/(1-ν), k_t = 4Ga/(2-ν) with a = √(rδ/2) for identical spheres."""
    E, nu, r, d = 59e9, 0.2, 1e-3, 1e-6
    law = HertzMindlin(E, nu)
    G = E / (2 * (1 + nu))
    a = math.sqrt(r * d / 2)
    st = law.state_at_overlap(d, r)
    assert st.k_n == pytest.approx(2 * G * a / (1 - nu), rel=1e-13)
    assert st.k_t == pytest.approx(4 * G * a / (2 - nu), rel=1e-13)
    assert law.overlap_for_force(law.force(d, r), r) == pytest.approx(d, rel=1e-13)


def test_rayleigh_time_of_glass():
    law = HertzMindlin(59e9, 0.2)
    G = 59e9 / 2.4
    expected = math.pi * 0.4e-3 * math.sqrt(2500 / G) / (0.1631 * 0.2 + 0.8766)
    assert law.rayleigh_time(0.4e-3, 2500) == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize("name", ["square", "hexagonal", "sc", "bcc", "fcc"])
@pytest.mark.parametrize("law,p", [(Hooke(1e5), 50.0), (HertzMindlin(), 2e5)])
def test_confine_reproduces_the_pressure(name, law, p):
    """The compressed lattice's contact forces give back the target pressure,
    p = Z l f / (2 d V(l)), on the compressed cell."""
    lat, st = confine(Lattice(name, 1e-3, 2500.0), law, pressure=p)
    assert lat.spacing == pytest.approx(2e-3 - st.overlap, rel=1e-15)
    assert lat.pressure_from_force(st.force) == pytest.approx(p, rel=1e-10)
    assert st.overlap > 0 and st.force > 0


def test_confine_by_force_and_overlap_agree():
    law = HertzMindlin()
    lat = Lattice("fcc")
    _, s1 = confine(lat, law, overlap=1e-7)
    _, s2 = confine(lat, law, force=s1.force)
    assert s2.overlap == pytest.approx(1e-7, rel=1e-12)
    assert s2.k_n == pytest.approx(s1.k_n, rel=1e-12)


def test_spring_takes_no_pressure():
    with pytest.raises(InputError, match="pressure.*linear spring"):
        confine(Lattice("sc"), LinearSpring(), pressure=1e5)


def test_one_sided_contacts_need_exactly_one_load():
    with pytest.raises(InputError, match="exactly one load"):
        confine(Lattice("sc"), Hooke())
    with pytest.raises(InputError, match="exactly one load"):
        confine(Lattice("sc"), HertzMindlin(), pressure=1e5, overlap=1e-7)


def test_impossible_pressure_is_refused():
    with pytest.raises(InputError, match="half the radius"):
        confine(Lattice("square"), Hooke(1e5), pressure=2e5)


@pytest.mark.parametrize(
    "make,match",
    [
        (lambda: LinearSpring(0.0), "k_n"),
        (lambda: LinearSpring(-1.0), "k_n"),
        (lambda: LinearSpring(1e5, -1.0), "k_t"),
        (lambda: Hooke(float("nan")), "k_n"),
        (lambda: HertzMindlin(0.0), "youngs_modulus"),
        (lambda: HertzMindlin(59e9, 0.5), "poisson_ratio"),
        (lambda: HertzMindlin(59e9, -1.0), "poisson_ratio"),
        (lambda: HertzMindlin(59e9, "0.2"), "poisson_ratio"),
    ],
)
def test_bad_contact_parameters(make, match):
    with pytest.raises(InputError, match=match):
        make()


def test_bad_loads():
    with pytest.raises(InputError, match="pressure"):
        confine(Lattice("sc"), HertzMindlin(), pressure=-1.0)
    with pytest.raises(InputError, match="overlap"):
        confine(Lattice("sc"), HertzMindlin(), overlap=0.0)
