"""Published values of the reference study, kept apart from what granwave derives.

Source: L. de Mol, *Wave propagation in granular material: theoretical and
numerical analysis in comparison to experimental data*, master thesis,
Ruhr-University Bochum, 2013 (``shared/reference``). Values are copied as
printed (rounded); they are references to compare with, not truth:
``validation/theory/README.md`` lists where they disagree with the theory.

Keys are granwave lattice names; the thesis had no FCC results. Units SI.
"""

from __future__ import annotations

import math

THESIS_LATTICE_PARAMETERS = {"radius": 1e-3, "density": 2000.0, "k_n": 1e5, "mass_2d": 6.3e-3, "mass_3d": 8.38e-6}
"""Table 4.3 (r [m], ρ [kg/m³], k [N/m], m [kg])."""

TABLE_4_2 = {  # Z, ψ, ρ_bulk [kg/m³]
    "square": (4, math.pi / 4, 1570.80),
    "hexagonal": (6, math.pi / (2 * math.sqrt(3)), 1813.80),
    "sc": (6, math.pi / 6, 1047.20),
    "bcc": (8, math.sqrt(3) * math.pi / 8, 1360.35),
}
"""Table 4.2: lattice properties."""

TABLE_4_4 = {  # Σ n_3⁴ over the Z contacts, |l_b| in units of r, V in units of r^d, M [Pa]
    "square": (2.0, 2.0, 4.0, 100.00e3),
    "hexagonal": (9.0 / 4.0, 2.0, math.sqrt(3) / 2 * 4.0, 129.9e3),
    "sc": (2.0, 2.0, 8.0, 50.00e6),
    "bcc": (8.0 / 9.0, 2.0, 4.0 * math.sqrt(3), 25.66e6),
}
"""Table 4.4: the ingredients of M = C_3333 by virtual displacement."""

TABLE_4_5 = {"square": (7.98, 100.00e3), "hexagonal": (8.46, 129.90e3), "sc": (218.51, 50.00e6), "bcc": (137.34, 25.66e6)}
"""Table 4.5: virtual displacement, (v_P [m/s], M [Pa])."""

TABLE_4_7 = {"square": (7.98, 99.96e3), "hexagonal": (8.46, 129.85e3), "sc": (218.47, 49.98e6), "bcc": (145.64, 28.87e6)}
"""Table 4.7: dispersion relation, (v_P [m/s], M [Pa])."""

TABLE_4_8 = {"square": (7.98, 100.00e3), "hexagonal": (8.47, 130.09e3), "sc": (217.79, 49.67e6), "bcc": (150.92, 30.98e6)}
"""Table 4.8: Hooke's law (DEM), (v_P [m/s], M [Pa])."""

TABLE_4_10 = {"square": (7.92, 98.61e3), "hexagonal": (8.40, 128.09e3), "sc": (216.97, 49.30e6), "bcc": (144.70, 28.48e6)}
"""Table 4.10: wave propagation (DEM, kinetic-energy method 1), (v_P [m/s], M [Pa])."""

TABLE_4_11 = {"square": (7.60, 90.82e3), "hexagonal": (8.33, 125.83e3), "sc": (218.61, 50.05e6), "bcc": (144.58, 28.44e6)}
"""Table 4.11: Fourier transform (DEM), (v_P [m/s], M [Pa])."""

TABLE_4_6_LAYER_SPACING = {"square": 2.0, "hexagonal": math.sqrt(3), "sc": 2.0, "bcc": 2.0 / math.sqrt(3), "fcc": math.sqrt(2)}
"""Table 4.6: λ_min / 2 in units of r (layer spacing along the propagation axis);
k_min = 2π/((N-1) h), k_max = π/h."""
