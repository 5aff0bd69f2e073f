"""Tests written against the survivors of the sampled mutation run of session 6 in granwave/signal/
(validation/mutation/README.md lists each survivor and the test that kills it, or why it is kept). Each
holds the code to an answer of its own: scipy's weighted least squares, a closed form. Engine-free.
"""

import numpy as np
import pytest
from scipy.optimize import curve_fit

from granwave import InputError


def test_low_k_speed_error_is_scipys_weighted_least_squares():
    """ω/k = v + a k² + b k⁴ with noise, weights k: v and its standard error equal scipy's curve_fit with
    σ_i ∝ 1/k_i and the residual-scaled covariance (absolute_sigma=False)."""
    from granwave.signal.fourier import Ridge, low_k_speed

    rng = np.random.default_rng(7)
    k = np.linspace(50.0, 1200.0, 23)
    c = 600.0 - 4e-5 * k**2 + 2e-11 * k**4 + rng.normal(0.0, 2.0, k.size)
    fit = low_k_speed(Ridge(k, c * k, np.ones_like(k)), k_max=float(k.max()))
    popt, pcov = curve_fit(lambda k, v, a, b: v + a * k**2 + b * k**4, k, c, p0=[600.0, 0.0, 0.0], sigma=1.0 / k,
                           absolute_sigma=False)
    assert fit.n == 23
    assert fit.v == pytest.approx(popt[0], rel=1e-9)
    assert fit.v_err == pytest.approx(np.sqrt(pcov[0, 0]), rel=1e-6)
    assert 0.1 < fit.v_err < 5.0  # the noise (2 m/s per point) shows in the error


def test_hooke_modulus_closed_form_defaults_and_refusals():
    """M = F l / (A Δl); a result made without run data records no steps and no kinetic energy; a
    non-positive length or area is refused whichever of the two it is."""
    from granwave.signal.hooke import hooke_modulus

    res = hooke_modulus(2.0, 0.1, 1e-4, 1e-6)
    assert res.M == pytest.approx(2.0 * 0.1 / (1e-4 * 1e-6), rel=1e-15)
    assert res.steps == 0 and res.kinetic == 0.0 and res.relaxed is True
    for length, area in ((-0.1, 1e-4), (0.0, 1e-4), (0.1, -1e-4), (0.1, 0.0)):
        with pytest.raises(InputError, match="length and area"):
            hooke_modulus(2.0, length, area, 1e-6)
