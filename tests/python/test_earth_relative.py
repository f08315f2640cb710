"""The Earth-relative columns read as an analyst reads them, checked with GeographicLib (Karney's
own Python implementation, independent of the Rust port rocketsim uses)."""

import numpy as np
import pytest
from geographiclib.geodesic import Geodesic

import rocketsim

COLUMNS = [
    "ground_range_m",
    "cross_range_m",
    "v_north_m_s",
    "v_east_m_s",
    "v_down_m_s",
    "vertical_speed_m_s",
    "flight_path_angle_deg",
    "heading_deg",
]


def test_the_columns_are_there_with_their_names():
    assert set(COLUMNS) <= set(rocketsim.column_names())


def test_ground_range_is_the_geodesic_distance_from_the_pad(rigid_flight):
    c = rigid_flight.columns
    lat, lon = c["lat_deg"], c["lon_deg"]
    # The first sample is on the pad (held down from -1 s): the site.
    assert c["ground_range_m"][0] == pytest.approx(0.0, abs=1e-3)
    g = Geodesic.WGS84
    for i in range(0, len(lat), 97):
        inv = g.Inverse(lat[0], lon[0], lat[i], lon[i])
        # Both are Karney's algorithm, accurate to 15 nm: 1 mm is round-off of the latitudes.
        assert c["ground_range_m"][i] == pytest.approx(inv["s12"], abs=1e-3), i


def test_velocity_speed_and_angles_agree(rigid_flight):
    c = rigid_flight.columns
    flying = rigid_flight.time > 1.0
    vn, ve, vd = c["v_north_m_s"][flying], c["v_east_m_s"][flying], c["v_down_m_s"][flying]
    np.testing.assert_array_equal(c["vertical_speed_m_s"][flying], -vd)
    fpa = np.radians(c["flight_path_angle_deg"][flying])
    np.testing.assert_allclose(np.tan(fpa) * np.hypot(vn, ve), -vd, rtol=1e-9, atol=1e-9)
    hdg = c["heading_deg"][flying]
    assert np.all((hdg >= 0.0) & (hdg < 360.0))
    np.testing.assert_allclose(np.degrees(np.arctan2(ve, vn)) % 360.0, hdg, atol=1e-9)
    # The paper's vehicle climbs all through its powered flight.
    assert np.all(c["vertical_speed_m_s"][flying] > 0.0)
    # Held on the pad it has no direction of motion.
    assert np.isnan(c["heading_deg"][0]) and np.isnan(c["flight_path_angle_deg"][0])


def test_the_columns_reach_at(rigid_flight):
    s = rigid_flight.at(60.0)
    for k in COLUMNS:
        assert k in s
    assert s["ground_range_m"] > 1e4 and abs(s["cross_range_m"]) < 100.0
