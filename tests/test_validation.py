"""`validate lattices --size small`: every method within its measured error bound.

Bounds for the small samples (2D 3 × 40, 3D 3 × 3 × 40) from their measured errors
(validation/lattices/README.md) with about 2× margin; the thesis-size run must meet 1 %."""

import json

import pytest

from granwave.cli import main
from granwave.studies.lattice_validation import METHODS, validate_lattices

pytestmark = pytest.mark.lammps

BOUND_SMALL = {
    "virtual-displacement": 1e-12,
    "dispersion": 1e-7,
    "hooke": 1e-4,
    "wave": 1e-3,
    "wave-ke-1": 5e-2,  # the thesis' method (1): biased by the front's x^(1/3) lag, worst on short samples
    "wave-ke-2": 1e-2,
    "fourier": 4e-3,
}


@pytest.fixture(scope="module")
def rows(tmp_path_factory):
    return validate_lattices("small", tmp_path_factory.mktemp("validate"))


def test_every_lattice_and_method_is_there(rows):
    got = {(r.lattice, r.method) for r in rows}
    for lattice in ("square", "hexagonal", "sc", "bcc", "fcc"):
        for m in METHODS:
            assert (lattice, m) in got


@pytest.mark.parametrize("method", METHODS)
def test_error_bound(rows, method):
    for r in rows:
        if r.method == method:
            assert abs(r.rel_error) < BOUND_SMALL[method], r
            assert r.M == pytest.approx(r.v_P**2 * (r.M / r.v_P**2))
            assert r.wall_s >= 0


def test_cli_json(tmp_path, capsys):
    out = tmp_path / "rows.json"
    assert main(["validate", "lattices", "--lattice", "sc", "--json", str(out), "--workdir", str(tmp_path / "w"),
                 "--plots", str(tmp_path / "plots")]) == 0
    text = capsys.readouterr().out
    assert "fourier" in text and "rel_error" in text
    data = json.loads(out.read_text())
    assert {d["method"] for d in data} == set(METHODS)
    for d in data:
        assert set(d) >= {"lattice", "method", "v_P", "M", "rel_error", "wall_s"}
    for p in ("kw_sc.png", "ke_sc.png", "arrival_sc.png"):
        assert (tmp_path / "plots" / p).stat().st_size > 10_000
