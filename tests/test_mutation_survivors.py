"""Tests written against mutants that survived the mutation run (validation/mutation/README.md): each
holds the code to an answer of its own (a closed form written out here, or a second route to the same
number), so that the bug the mutant stands for fails here. Validation tests unless a docstring says
"regression guard". Engine-free.
"""

import math

import numpy as np
import pytest

from granwave import Hooke, HertzMindlin, InputError, Lattice, LinearSpring, confine
from granwave.theory.static import displacement_gradient, static_moduli

# --------------------------------------------------------------------------------------------------
# theory/static.py: the tangential springs and the particles' rotation, by the energy route
#
# W(F, θ) = ½ Σ_c [φ(|F b_c|) + ½ k_t |δ_c|²],  φ(l') = −f0 (l' − l) + ½ k_n (l' − l)²,
# δ_c = (I − n'n') (H b_c − 2 r θ × n_c)  (the tangential stretch of a contact when every sphere turns by θ),
# θ* minimises W at fixed F (W is quadratic in θ: its gradient and Hessian by complex steps are exact), and the
# Cauchy stress is σ = (1/(V det F)) ∂W/∂F(F, θ*) Fᵀ (the envelope theorem: ∂W/∂θ = 0 at θ*). To first order in
# the strain this is the stress granwave's static response must give; the moduli are central differences.


def _energy_moduli(lat, st, e=1e-6):
    b = lat.branch_vectors
    l0 = np.linalg.norm(b, axis=1)
    n0 = b / l0[:, None]
    r, V = lat.radius, lat.cell_volume

    def W(F, theta):
        H = F - np.eye(3)
        bp = b @ F.T
        lp = np.sqrt(np.sum(bp * bp, axis=1))
        n = bp / lp[:, None]
        rel = b @ H.T - 2 * r * np.cross(np.broadcast_to(theta, n0.shape), n0)
        dt = rel - n * np.sum(n * rel, axis=1)[:, None]
        x = lp - l0
        return 0.5 * np.sum(-st.force * x + 0.5 * st.k_n * x * x + 0.5 * st.k_t * np.sum(dt * dt, axis=1))

    h = 1e-30

    def grad_theta(F, theta):
        return np.array([W(F.astype(complex), theta + 1j * h * np.eye(3)[k]).imag / h for k in range(3)])

    def stress(F):
        theta = np.zeros(3)
        if st.k_t > 0:
            g0 = grad_theta(F, np.zeros(3))
            A = np.column_stack([grad_theta(F, np.eye(3)[k]) - g0 for k in range(3)])
            theta = np.linalg.lstsq(A, -g0, rcond=None)[0]
        dW = np.empty((3, 3))
        for i in range(3):
            for j in range(3):
                E = np.zeros((3, 3), dtype=complex)
                E[i, j] = 1j * h
                dW[i, j] = W(F + E, theta.astype(complex)).imag / h
        return dW @ F.T / (V * np.linalg.det(F))

    voigt = ((0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1))
    C = np.empty((6, 6))
    for j, (p, q) in enumerate(voigt):
        Fp, Fm = np.eye(3), np.eye(3)
        Fp[p, q] += e
        Fm[p, q] -= e
        d = (stress(Fp) - stress(Fm)) / (2 * e)
        C[:, j] = [d[a, c] for a, c in voigt]
    return C


TANGENTIAL = {
    "sc-spring": lambda: confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(1e5, 4e4)),
    "sc-soft-spring": lambda: confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(1.0, 0.4)),  # k in N/m of order 1
    "bcc-hooke-confined": lambda: confine(Lattice("bcc", 1e-3, 2000.0), Hooke(1e5, 3e4), pressure=5e5),
    "fcc-hertz-2bar": lambda: confine(Lattice("fcc", 1e-3, 2500.0), HertzMindlin(59e9, 0.2), pressure=2e5),
}


@pytest.mark.parametrize("case", list(TANGENTIAL))
def test_static_moduli_with_tangential_springs_are_the_energy_route(case):
    lat, st = TANGENTIAL[case]()
    C = static_moduli(lat, st, 1e-6)
    ref = _energy_moduli(lat, st, 1e-6)
    np.testing.assert_allclose(C, ref, rtol=0, atol=1e-8 * np.abs(ref).max())


def test_static_moduli_of_sc_springs_closed_form():
    """Unloaded SC with springs k_n, k_t (l = 2r, V = l³): C11 = C22 = C33 = k_n/l, C44 = C55 = C66 = k_t/(2l)
    (a simple shear γ turns every sphere by γ/2 and stretches the axial and the transverse contacts by γl/2
    each), every other entry 0; Voigt order 11, 22, 33, 23, 13, 12."""
    kn, kt, l = 1e5, 4e4, 2e-3
    lat, st = confine(Lattice("sc", 1e-3, 2000.0), LinearSpring(kn, kt))
    expected = np.diag([kn / l] * 3 + [kt / (2 * l)] * 3)
    np.testing.assert_allclose(static_moduli(lat, st), expected, rtol=0, atol=1e-7 * kn / l)


def test_displacement_gradient_of_each_voigt_component():
    """Voigt order 11, 22, 33, 23, 13, 12: stretches on the diagonal, a shear (i, j) as u_i = γ x_j; the
    index is 0-5 only."""
    expected = [(0, 0), (1, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
    for k, (i, j) in enumerate(expected):
        H = np.zeros((3, 3))
        H[i, j] = 1e-3
        np.testing.assert_array_equal(displacement_gradient(k, 1e-3), H)
    for bad in (6, -1):
        with pytest.raises(InputError, match="Voigt index"):
            displacement_gradient(bad, 1e-3)
