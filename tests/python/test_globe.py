"""The range's view: `rocketsim run --out DIR` writes flight.czml and flight.kml. Read back with
real clients (czml3's pydantic models for every CZML packet, Python's XML parser for the KML)
and checked against the flight's own trajectory.csv, converted to ECEF here with the closed
form of the WGS84 geodetic-to-ECEF transformation (not the code that wrote the files)."""

import csv
import datetime
import json
import os
import pathlib
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

czml3 = pytest.importorskip("czml3")

REPO = pathlib.Path(__file__).resolve().parents[2]
TARGET = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
CLI = TARGET / "debug" / "rocketsim"
KML = "{http://www.opengis.net/kml/2.2}"
GX = "{http://www.google.com/kml/ext/2.2}"
A, F = 6378137.0, 1.0 / 298.257223563
E2 = F * (2.0 - F)
EPOCH = datetime.datetime(2008, 6, 1, 12, 0, 0, tzinfo=datetime.timezone.utc)


def ecef(lat_deg, lon_deg, h):
    lat, lon = np.radians(lat_deg), np.radians(lon_deg)
    n = A / np.sqrt(1.0 - E2 * np.sin(lat) ** 2)
    return np.stack(
        [
            (n + h) * np.cos(lat) * np.cos(lon),
            (n + h) * np.cos(lat) * np.sin(lon),
            (n * (1.0 - E2) + h) * np.sin(lat),
        ],
        axis=-1,
    )


def utc(text):
    return datetime.datetime.strptime(text, "%Y-%m-%dT%H:%M:%S.%fZ").replace(
        tzinfo=datetime.timezone.utc
    )


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    if not CLI.exists():
        pytest.fail(f"{CLI} is not built: run `cargo build -p rocketsim-cli`")
    d = tmp_path_factory.mktemp("globe")
    r = subprocess.run(
        [str(CLI), "run", "--fidelity", "multibody", "--out", str(d), "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    rows = list(csv.DictReader(open(d / "trajectory.csv")))
    return d, json.loads(r.stdout), rows


def body_rows(rows, body):
    return [r for r in rows if r["body"] == body]


def test_every_czml_packet_validates_and_the_paths_are_the_flights(out):
    d, run, rows = out
    packets = json.loads((d / "flight.czml").read_text())
    # czml3's models refuse what CZML does not allow: every packet is read, none skipped.
    models = [czml3.Packet(**p) for p in packets]
    czml3.Document(packets=models)
    assert len(models) == len(packets)
    # ... and they do refuse (a position of two numbers, an interval that is not one).
    for bad in ({"position": {"cartesian": [1.0, 2.0]}}, {"availability": "yesterday"}):
        with pytest.raises(ValueError):
            czml3.Packet(id="bad", **bad)
    assert packets[0]["id"] == "document" and packets[0]["version"] == "1.0"
    by_id = {p["id"]: p for p in packets}
    bodies = {r["body"] for r in rows}
    assert {f"body/{b}" for b in bodies} <= set(by_id)
    for b in bodies:
        p = by_id[f"body/{b}"]
        pos = p["position"]
        assert pos["referenceFrame"] == "FIXED"
        c = np.array(pos["cartesian"]).reshape(-1, 4)
        start = utc(pos["epoch"])
        assert start == EPOCH - datetime.timedelta(seconds=1.0)  # the run starts at -1 s
        # One value per time: at an event the state after it (the last row at that time).
        mine = {}
        for r in body_rows(rows, b):
            mine[float(r["time_s"])] = r
        times = np.array(sorted(mine))
        np.testing.assert_allclose(c[:, 0], times + 1.0, atol=1e-9)
        want = ecef(
            np.array([float(mine[t]["lat_deg"]) for t in times]),
            np.array([float(mine[t]["lon_deg"]) for t in times]),
            np.array([float(mine[t]["alt_m"]) for t in times]),
        )
        # trajectory.csv prints 6 decimals of a degree (0.1 m) and of a metre.
        assert np.max(np.linalg.norm(c[:, 1:] - want, axis=1)) < 0.2, b
        q = np.array(p["orientation"]["unitQuaternion"]).reshape(-1, 5)
        np.testing.assert_allclose(np.linalg.norm(q[:, 1:], axis=1), 1.0, atol=1e-12)
    # On the pad the body's x axis (the nose) is the local vertical, in ECEF.
    q = np.array(by_id["body/vehicle"]["orientation"]["unitQuaternion"]).reshape(-1, 5)[0]
    x, y, z, w = q[1:]
    nose = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])
    r0 = rows[0]
    lat, lon = np.radians(float(r0["lat_deg"])), np.radians(float(r0["lon_deg"]))
    up = np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
    assert np.linalg.norm(nose - up) < 1e-6
    # Every event and every impact is a point.
    events = [p for p in packets if p["id"].startswith("event/")]
    assert [p["name"] for p in events] == [e["name"] for e in run["events"]]
    impacts = {p["id"] for p in packets if p["id"].startswith("impact/")}
    assert impacts == {f"impact/{i['body']}" for i in run["impacts"]} and impacts


def test_the_kml_parses_and_its_coordinates_are_the_flights(out):
    d, run, rows = out
    root = ET.parse(d / "flight.kml").getroot()
    doc = root.find(f"{KML}Document")
    assert "WGS84 ellipsoid" in doc.find(f"{KML}description").text
    folders = {f.find(f"{KML}name").text: f for f in doc.findall(f"{KML}Folder")}
    for b in {r["body"] for r in rows}:
        marks = folders[b].findall(f"{KML}Placemark")
        line = marks[0].find(f"{KML}LineString")
        assert line.find(f"{KML}altitudeMode").text == "absolute"
        coords = np.array(
            [[float(x) for x in c.split(",")] for c in line.find(f"{KML}coordinates").text.split()]
        )
        mine = body_rows(rows, b)
        want = np.array([[float(r["lon_deg"]), float(r["lat_deg"]), float(r["alt_m"])] for r in mine])
        assert coords.shape == want.shape, b
        assert np.max(np.abs(coords[:, :2] - want[:, :2])) < 2e-6
        assert np.max(np.abs(coords[:, 2] - want[:, 2])) < 2e-3
        track = marks[1].find(f"{GX}Track")
        whens = [utc(w.text) for w in track.findall(f"{KML}when")]
        gx = track.findall(f"{GX}coord")
        assert len(whens) == len(gx) == len(mine)
        # Its times are the epoch plus the flight time.
        for w, r in zip(whens[::500], mine[::500]):
            assert abs((w - EPOCH).total_seconds() - float(r["time_s"])) < 1e-6
    names = [p.find(f"{KML}name").text for p in folders["events"].findall(f"{KML}Placemark")]
    assert names == [e["name"] for e in run["events"]]
    assert len(folders["impacts"].findall(f"{KML}Placemark")) == len(run["impacts"])


def test_a_campaigns_impacts_and_their_ellipses_for_the_range(tmp_path):
    d = tmp_path / "mc"
    subprocess.run(
        [str(CLI), "mc", "--runs", "5", "--fidelity", "point-mass", "--jobs", "2", "--out", str(d)],
        capture_output=True,
        text=True,
        check=True,
    )
    runs = list(csv.DictReader(open(d / "runs.csv")))
    lat = np.array([float(r["iip_lat_deg"]) for r in runs])
    lon = np.array([float(r["iip_lon_deg"]) for r in runs])
    root = ET.parse(d / "impacts.kml").getroot()
    (folder,) = root.find(f"{KML}Document").findall(f"{KML}Folder")
    assert folder.find(f"{KML}name").text.startswith("vehicle")
    marks = folder.findall(f"{KML}Placemark")
    points = [m for m in marks if m.find(f"{KML}Point") is not None]
    got = np.array(
        [[float(x) for x in m.find(f"{KML}Point/{KML}coordinates").text.split(",")] for m in points]
    )
    assert [m.find(f"{KML}name").text for m in points] == [f"run {r['run']}" for r in runs]
    np.testing.assert_allclose(got[:, 1], lat, atol=1e-9)
    np.testing.assert_allclose(got[:, 0], lon, atol=1e-9)
    # The ellipse, from the five points here: every vertex is at three standard deviations,
    # d' C^-1 d = 9 with C the points' north-east covariance on the mean sphere.
    r_mean = 6371008.8
    lat0, lon0 = lat.mean(), lon.mean()
    ne = np.stack(
        [np.radians(lat - lat0) * r_mean, np.radians(lon - lon0) * r_mean * np.cos(np.radians(lat0))]
    )
    c_inv = np.linalg.inv(np.cov(ne))
    (ring,) = [m for m in marks if m.find(f"{KML}Polygon") is not None]
    vertices = np.array(
        [[float(x) for x in v.split(",")] for v in ring.find(f".//{KML}coordinates").text.split()]
    )
    assert len(vertices) == 73 and np.all(vertices[0] == vertices[-1])
    dv = np.stack(
        [
            np.radians(vertices[:, 1] - lat0) * r_mean,
            np.radians(vertices[:, 0] - lon0) * r_mean * np.cos(np.radians(lat0)),
        ]
    )
    m2 = np.einsum("in,ij,jn->n", dv, c_inv, dv)
    np.testing.assert_allclose(m2, 9.0, rtol=1e-6)
    # The same in CZML, every packet valid.
    packets = json.loads((d / "impacts.czml").read_text())
    czml3.Document(packets=[czml3.Packet(**p) for p in packets])
    assert sum("point" in p for p in packets) == 5 and sum("polygon" in p for p in packets) == 1
