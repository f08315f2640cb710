"""The orbit columns against an independent implementation of the textbook's formulas
(Vallado, Fundamentals of Astrodynamics, RV2COE: the eccentricity vector from
((v² − μ/r)·r − (r·v)·v)/μ, angles by arccos with their quadrant checks), over random states,
to 1e-9; and a flight's columns consistent with themselves and with its inertial velocity.

(astropy has no orbital elements, and hapsira, which has them, pins numpy below the version
the rest of this environment uses, so the independent check is written here.)"""

import math

import numpy as np
import pytest

import rocketsim

MU = 3.986004418e14
RE = 6378137.0


def rv2coe(r, v, mu=MU):
    r, v = np.asarray(r, float), np.asarray(v, float)
    rn, vn = np.linalg.norm(r), np.linalg.norm(v)
    h = np.cross(r, v)
    hn = np.linalg.norm(h)
    n = np.cross([0.0, 0.0, 1.0], h)
    nn = np.linalg.norm(n)
    e = ((vn * vn - mu / rn) * r - np.dot(r, v) * v) / mu
    en = np.linalg.norm(e)
    xi = vn * vn / 2 - mu / rn
    a = -mu / (2 * xi)
    inc = math.acos(h[2] / hn)
    raan = math.acos(n[0] / nn)
    if n[1] < 0:
        raan = 2 * math.pi - raan
    argp = math.acos(np.dot(n, e) / (nn * en))
    if e[2] < 0:
        argp = 2 * math.pi - argp
    nu = math.acos(np.clip(np.dot(e, r) / (en * rn), -1, 1))
    if np.dot(r, v) < 0:
        nu = 2 * math.pi - nu
    p = hn * hn / mu
    return {
        "sma_m": a,
        "ecc": en,
        "inc_deg": math.degrees(inc),
        "raan_deg": math.degrees(raan),
        "argp_deg": math.degrees(argp),
        "true_anomaly_deg": math.degrees(nu),
        "apoapsis_alt_m": p / (1 - en) - RE,
        "periapsis_alt_m": p / (1 + en) - RE,
        "inertial_speed_m_s": vn,
        "inertial_fpa_deg": math.degrees(math.asin(np.dot(r, v) / (rn * vn))),
        "specific_energy_j_kg": xi,
    }


def coe2rv(a, e, i, raan, argp, nu, mu=MU):
    p = a * (1 - e * e)
    r_pf = np.array([math.cos(nu), math.sin(nu), 0.0]) * p / (1 + e * math.cos(nu))
    v_pf = np.array([-math.sin(nu), e + math.cos(nu), 0.0]) * math.sqrt(mu / p)

    def rz(t):
        return np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])

    def rx(t):
        return np.array([[1, 0, 0], [0, math.cos(t), -math.sin(t)], [0, math.sin(t), math.cos(t)]])

    m = rz(raan) @ rx(i) @ rz(argp)
    return m @ r_pf, m @ v_pf


def test_random_states_give_the_textbooks_elements_to_1e_9():
    rng = np.random.default_rng(20261224)
    for _ in range(500):
        a = rng.uniform(6.6e6, 4.2e7)
        e = rng.uniform(0.01, 0.9)
        if a * (1 - e) < 6.5e6:
            a = 6.5e6 / (1 - e) * 1.05
        els = (a, e, rng.uniform(0.05, math.pi - 0.05), rng.uniform(0, 2 * math.pi),
               rng.uniform(0, 2 * math.pi), rng.uniform(0, 2 * math.pi))
        r, v = coe2rv(*els)
        ours = rocketsim.orbital_elements(list(r), list(v))
        theirs = rv2coe(r, v)
        for k, want in theirs.items():
            got = ours[k]
            if k.endswith("_deg") and k not in ("inc_deg", "inertial_fpa_deg"):
                # Angles on a circle: compare the difference, wrapped.
                diff = abs((got - want + 180.0) % 360.0 - 180.0)
                assert diff <= 1e-9 * 360.0, (k, got, want)
            else:
                assert got == pytest.approx(want, rel=1e-9, abs=1e-9 * abs(a)), (k, got, want)
        # And the state they came from: the elements the state was built with.
        assert ours["sma_m"] == pytest.approx(els[0], rel=1e-9)
        assert ours["ecc"] == pytest.approx(els[1], rel=1e-9)


def test_undefined_elements_are_nan():
    r, v = [7e6, 0.0, 0.0], [0.0, math.sqrt(MU / 7e6), 0.0]
    o = rocketsim.orbital_elements(r, v)
    assert math.isnan(o["raan_deg"]) and math.isnan(o["argp_deg"]) and math.isnan(o["true_anomaly_deg"])
    assert o["inc_deg"] == pytest.approx(0.0, abs=1e-12)
    esc = rocketsim.orbital_elements(r, [0.0, 1.5 * math.sqrt(MU / 7e6), 0.0])
    assert esc["ecc"] > 1 and esc["sma_m"] < 0 and math.isnan(esc["apoapsis_alt_m"])


def test_a_flights_orbit_columns_agree_with_themselves_and_its_inertial_velocity(rigid_flight):
    c = rigid_flight.cutoff()
    # The launch frame is inertial: its velocity's norm is the inertial speed.
    assert c["inertial_speed_m_s"] == pytest.approx(math.sqrt(c["vx_m_s"] ** 2 + c["vy_m_s"] ** 2 + c["vz_m_s"] ** 2), rel=1e-12)
    # The apsides and the semi-major axis: r_a + r_p = 2a; the energy −μ/(2a).
    assert c["apoapsis_alt_m"] + c["periapsis_alt_m"] + 2 * RE == pytest.approx(2 * c["sma_m"], rel=1e-12)
    assert c["specific_energy_j_kg"] == pytest.approx(-MU / (2 * c["sma_m"]), rel=1e-12)
    # The paper's stage 2 is suborbital (a ballistic target 2000 km downrange): its periapsis
    # lies deep below the ground, its inclination near the launch site's 30° latitude or more.
    assert c["periapsis_alt_m"] < -1e6 and 30.0 <= c["inc_deg"] < 90.0
    # The columns are in the flight's table, and at() interpolates them.
    assert "sma_m" in rigid_flight.columns and np.isfinite(rigid_flight.at(60.0)["ecc"])
