"""atmosphere() and gravity() against published values and an independent numpy J2."""

import numpy as np
import pytest

import rocketsim

# WGS84 and the J2 of the reference (shared/reference/README.md: J2 = 1.08263e-3).
A = 6378137.0
F = 1 / 298.257223563
MU = 3.986004418e14
J2 = 1.08263e-3


def ecef(lat, lon, h):
    e2 = F * (2 - F)
    n = A / np.sqrt(1 - e2 * np.sin(lat) ** 2)
    return np.array(
        [(n + h) * np.cos(lat) * np.cos(lon), (n + h) * np.cos(lat) * np.sin(lon), (n * (1 - e2) + h) * np.sin(lat)]
    )


def j2_gravity_ecef(r):
    x, y, z = r
    rn = np.linalg.norm(r)
    k = 1.5 * J2 * (A / rn) ** 2
    s = 5 * (z / rn) ** 2
    return -MU / rn**3 * np.array([x * (1 + k * (1 - s)), y * (1 + k * (1 - s)), z * (1 + k * (3 - s))])


def test_sea_level_and_layer_bases_match_us76():
    # US76 Table I values; at 11 019.1 m geometric (11 km geopotential) p = 22 632 Pa.
    air = rocketsim.atmosphere([0.0, 11019.13, 20063.1, 32161.9])
    assert air["temperature_k"][0] == pytest.approx(288.15, abs=1e-9)
    assert air["pressure_pa"][0] == pytest.approx(101325.0, abs=1e-6)
    assert air["density_kg_m3"][0] == pytest.approx(1.2250, abs=5e-5)
    assert air["speed_of_sound_m_s"][0] == pytest.approx(340.29, abs=5e-3)
    np.testing.assert_allclose(air["pressure_pa"][1:], [22632.1, 5474.89, 868.019], rtol=2e-5)
    np.testing.assert_allclose(air["temperature_k"][1:], [216.65, 216.65, 228.65], atol=2e-3)


def test_atmosphere_keeps_the_shape_and_vanishes_above_1000_km():
    alt = np.linspace(0.0, 1.2e6, 12).reshape(3, 4)
    air = rocketsim.atmosphere(alt)
    assert air["density_kg_m3"].shape == (3, 4)
    rho = air["density_kg_m3"].ravel()
    assert np.all(np.diff(rho[:-1]) < 0)
    assert rho[-1] == 0.0
    scalar = rocketsim.atmosphere(5000.0)
    assert isinstance(scalar["pressure_pa"], float)


def test_gravity_matches_an_independent_j2_and_broadcasts():
    lat = np.radians(np.array([0.0, 30.0, -45.0, 89.0]))
    lon = np.radians(np.array([0.0, 120.0, -70.0, 10.0]))
    h = np.array([0.0, 10e3, 200e3, 1e6])
    got = rocketsim.gravity(np.degrees(lat), np.degrees(lon), h)
    assert got.shape == (4, 3)
    for i in range(4):
        sb, cb, sl, cl = np.sin(lat[i]), np.cos(lat[i]), np.sin(lon[i]), np.cos(lon[i])
        ned = np.array([[-sb * cl, -sl, -cb * cl], [-sb * sl, cl, -cb * sl], [cb, 0.0, -sb]])
        want = ned.T @ j2_gravity_ecef(ecef(lat[i], lon[i], h[i]))
        np.testing.assert_allclose(got[i], want, rtol=1e-12, atol=1e-12)
    # μ/a² (1 + 1.5 J2) on the equator at sea level.
    assert got[0, 2] == pytest.approx(MU / A**2 * (1 + 1.5 * J2), rel=1e-12)
    grid = rocketsim.gravity(30.0, [0.0, 90.0], 0.0)
    assert grid.shape == (2, 3)
    # Zonal: the field does not depend on longitude.
    np.testing.assert_allclose(grid[0], grid[1], rtol=1e-12, atol=1e-15)


def test_bad_latitude_is_a_value_error():
    with pytest.raises(ValueError, match="lat_deg"):
        rocketsim.gravity(95.0, 0.0, 0.0)
