"""Analytical lattice theory: the reference every simulated number is held against."""

from .dispersion import Dispersion, dispersion, dynamical_matrix, k_grid, k_range, long_wave_speeds
from .stiffness import (
    WaveSpeeds,
    christoffel,
    modulus_along,
    prestress_tensor,
    rotate_tensor,
    stiffness_tensor,
    voigt,
    wave_speeds,
)

__all__ = [
    "Dispersion",
    "dispersion",
    "dynamical_matrix",
    "k_grid",
    "k_range",
    "long_wave_speeds",
    "WaveSpeeds",
    "christoffel",
    "modulus_along",
    "prestress_tensor",
    "rotate_tensor",
    "stiffness_tensor",
    "voigt",
    "wave_speeds",
]
