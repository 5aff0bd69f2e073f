"""Signal analysis on synthetic signals with known answers."""

import math

import numpy as np
import pytest
from scipy.special import jv

from granwave import InputError
from granwave.signal.arrival import (
    arrival_times,
    first_peak_samples,
    front_fit_speed,
    kinetic_energy,
    linear_fit_speed,
    two_point_speed,
)
from granwave.signal.fourier import low_k_speed, pick_ridge, space_time_spectrum
from granwave.signal.hooke import hooke_modulus

RNG = np.random.default_rng(12345)


def test_first_peak_is_subsample_accurate():
    t = np.arange(200.0)
    for true in (50.0, 50.3, 77.77):
        g = np.exp(-0.5 * ((t - true) / 6.0) ** 2)
        assert first_peak_samples(g) == pytest.approx(true, abs=0.02)


def test_first_peak_takes_the_first_lobe_not_the_largest():
    t = np.arange(400.0)
    trace = 0.3 * np.exp(-0.5 * ((t - 100) / 5) ** 2) + np.exp(-0.5 * ((t - 250) / 5) ** 2)
    assert first_peak_samples(trace) == pytest.approx(100, abs=0.05)


def test_source_at_rest_start_and_silent_trace():
    assert first_peak_samples(np.array([1.0, 0.5, 0.2, 0.1])) == 0.0
    assert math.isnan(first_peak_samples(np.zeros(10)))
    assert math.isnan(first_peak_samples(np.linspace(0, 1, 10)))  # still rising: not arrived


def test_travelling_pulse_of_known_speed():
    v, dx, dt = 250.0, 2e-3, 2e-7
    x = np.arange(60) * dx
    t = np.arange(4000) * dt
    sig = np.exp(-0.5 * ((t[:, None] - 1e-5 - x[None, :] / v) / 3e-6) ** 2)
    ta = arrival_times(sig, t)
    np.testing.assert_allclose(ta, 1e-5 + x / v, atol=0.05 * dt)
    assert linear_fit_speed(x, ta).v == pytest.approx(v, rel=1e-4)
    assert two_point_speed(x[5], ta[5], x[50], ta[50]) == pytest.approx(v, rel=1e-4)


def test_noisy_pulse_still_gives_the_speed():
    v, dx, dt = 250.0, 2e-3, 2e-7
    x = np.arange(60) * dx
    t = np.arange(4000) * dt
    sig = np.exp(-0.5 * ((t[:, None] - 1e-5 - x[None, :] / v) / 3e-6) ** 2)
    sig = sig + 0.01 * RNG.standard_normal(sig.shape) ** 2  # non-negative noise, like an energy
    ta = arrival_times(sig, t, rel_height=0.2)
    fit = linear_fit_speed(x, ta)
    assert fit.v == pytest.approx(v, rel=5e-3)
    assert abs(fit.v - v) < 4 * fit.v_err + 1e-9


def test_front_fit_removes_the_cube_root_lag():
    v, b, c = 218.5, 3e-5, 2e-6
    d = np.linspace(2e-3, 0.4, 150)
    t = d / v + b * np.cbrt(d) + c + 1e-9 * RNG.standard_normal(d.size)
    fit = front_fit_speed(d, t)
    assert fit.v == pytest.approx(v, rel=1e-5)
    assert abs(linear_fit_speed(d, t).v / v - 1) > 5e-3  # the plain fit is biased by the lag


def test_exact_chain_front():
    """Infinite chain kicked at site 0: v_n(t) = v0 J_2n(ω_m t), ω_m = 2√(k/m); the long-wave
    speed is c = h ω_m / 2. First kinetic-energy peaks + front fit recover c."""
    h, wm = 2e-3, 2.0 * 109254.8
    c = h * wm / 2
    n = np.arange(0, 121)
    t = np.linspace(0, 1.3 * n[-1] * h / c, 8000)
    v = jv(2 * n[None, :], wm * t[:, None])
    ta = arrival_times(kinetic_energy(v, 1.0), t)
    fit = front_fit_speed(n[5:] * h, ta[5:])
    assert fit.v == pytest.approx(c, rel=2e-3)
    two = two_point_speed(0.0, ta[0], n[-1] * h, ta[-1])
    assert abs(two / c - 1) > abs(fit.v / c - 1)  # the two-point speed carries the front's lag


def test_input_checks():
    with pytest.raises(InputError, match="shape"):
        arrival_times(np.zeros((5, 3)), np.arange(4.0))
    with pytest.raises(InputError, match="uniformly"):
        arrival_times(np.zeros((4, 3)), np.array([0.0, 1.0, 3.0, 4.0]))
    with pytest.raises(InputError, match="at least 3"):
        linear_fit_speed([1.0, 2.0], [1.0, 2.0])
    with pytest.raises(InputError, match="rel_height"):
        first_peak_samples(np.ones(5), 0.0)
    with pytest.raises(InputError, match="differ"):
        two_point_speed(0.0, 1.0, 1.0, 1.0)


def test_kinetic_energy():
    assert kinetic_energy(np.array([2.0]), 3.0)[0] == 6.0
    assert kinetic_energy(np.ones((4, 5, 3)), 2.0).shape == (4, 5)


def test_plane_wave_lands_on_its_bin():
    nx, dx, nt, dt = 64, 1e-3, 2048, 1e-6
    k0 = 2 * math.pi * 5 / (nx * dx)
    w0 = 2 * math.pi * 12345.6
    x = np.arange(nx) * dx
    t = np.arange(nt) * dt
    f = np.cos(k0 * x[None, :] - w0 * t[:, None])
    spec = space_time_spectrum(f, dt, dx, "periodic")
    assert spec.dk == pytest.approx(2 * math.pi / (nx * dx))
    assert spec.domega == pytest.approx(2 * math.pi / (4 * 2048 * dt))
    j, i = np.unravel_index(np.argmax(spec.amplitude), spec.amplitude.shape)[::-1]
    assert spec.k[j] == pytest.approx(k0)  # a +x wave at positive k
    r = pick_ridge(spec, min_rel_amplitude=0.5)
    assert r.k[0] == pytest.approx(k0) and r.omega[0] == pytest.approx(w0, rel=2e-5)


def test_fixed_free_modes_recover_the_chain_dispersion():
    """Standing modes of a fixed-free chain, sin(k_m x_j) cos(ω_m t) with the exact chain
    frequencies; the extension puts each on its bin and the low-k fit returns c."""
    N, h, c = 60, 2e-3, 218.5
    wm = 2 * c / h
    j = np.arange(N)
    km = (2 * np.arange(1, N + 1) - 1) * math.pi / ((2 * N - 1) * h)
    om = wm * np.sin(km * h / 2)
    T = 30 * (4 * N * h / c)
    t = np.linspace(0, T, 40000, endpoint=False)
    amp = 1.0 / np.arange(1, N + 1)
    f = (np.sin(km[None, :] * j[:, None] * h)[None, :, :] * (amp * np.cos(om[None, :] * t[:, None]))[:, None, :]).sum(-1)
    spec = space_time_spectrum(f, t[1] - t[0], h, "fixed-free")
    r = pick_ridge(spec)
    np.testing.assert_allclose(r.k[: N // 2], km[: N // 2], rtol=1e-12)
    np.testing.assert_allclose(r.omega[: N // 2], om[: N // 2], rtol=2e-4)
    fit = low_k_speed(r, 0.5 * math.pi / h)
    assert fit.v == pytest.approx(c, rel=2e-5)


def test_low_k_fit_needs_points():
    from granwave.signal.fourier import Ridge

    with pytest.raises(InputError, match="record longer"):
        low_k_speed(Ridge(np.array([1.0, 2.0]), np.array([1.0, 2.0]), np.ones(2)), 10.0)


def test_hooke_modulus(tmp_path):
    p = tmp_path / "hooke_result.txt"
    p.write_text("step 1000 ke 1e-20 dl 2e-6 force 0.5\n")
    h = hooke_modulus(p, {"force": 0.5, "length": 0.1, "area": 1e-4, "steps_limit": 5000})
    assert h.M == pytest.approx(0.5 * 0.1 / (1e-4 * 2e-6)) and h.relaxed
    assert h.v_P(1000.0) == pytest.approx(math.sqrt(h.M / 1000.0))
