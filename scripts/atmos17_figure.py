#!/usr/bin/env python3
"""NASA's two-stage rocket to orbit (NESC check case 17) flown by rocketsim against NASA's
SIM 06: the figure of VALIDATION.md and the every-10-s comparison behind it.

    .venv/bin/python scripts/atmos17_figure.py            # writes data/nesc/atmos_17.png and
                                                          # data/nesc/atmos_17_comparison.csv
    .venv/bin/python scripts/atmos17_figure.py --out DIR  # elsewhere

It flies data/nesc/atmos_17/vehicle.toml at point mass, rigid body and multibody twice: as
declared (NASA's model files), and with the two inputs SIM 06 used instead (its reference area
pi*1.5^2 m^2 and its start at 0.1 m/s straight up: data/nesc/README.md). Every 10 s it sets
rocketsim's values beside SIM 06's in NASA's quantities and axes: altitude, latitude,
longitude, the Earth-relative north/east/down velocity, the Euler angles from north-east-down
and the body rates relative to inertial space (NASA's body y is rocketsim's z and NASA's z
rocketsim's -y, so NASA's roll is rocketsim's + 90 deg and its rates are rocketsim's p, r, -q).
Needs the rocketsim module and matplotlib (both in the test environment, .venv).
"""
import argparse
import csv
import math
import pathlib

import rocketsim

ROOT = pathlib.Path(__file__).resolve().parents[1]
VEHICLE = ROOT / "data" / "nesc" / "atmos_17" / "vehicle.toml"
SIM06 = ROOT / "data" / "nesc" / "atmos_17.csv"
FT = 0.3048
FIDELITIES = ("point-mass", "rigid-body", "multibody")
SIM06_INPUTS = {
    "aero.full.reference_area_m2": math.pi * 1.5**2,
    "aero.upper.reference_area_m2": math.pi * 1.5**2,
    "initial.velocity_ned_m_s": [0.0, 0.0, -0.1],
}
QUANTITIES = [
    "alt_m", "lat_deg", "lon_deg", "v_north_m_s", "v_east_m_s", "v_down_m_s",
    "yaw_deg", "pitch_deg", "roll_deg", "p_deg_s", "q_deg_s", "r_deg_s",
]


def sim06():
    """SIM 06 every 10 s in QUANTITIES' units: {time: [values]}."""
    rows = {}
    with open(SIM06, newline="") as f:
        for r in csv.DictReader(f):
            t = round(float(r["time_s"]), 6)
            x = lambda k: float(r[k])  # noqa: E731
            rows[t] = [
                x("altitudeMsl_ft") * FT, x("latitude_deg"), x("longitude_deg"),
                x("feVelocity_ft_s_X") * FT, x("feVelocity_ft_s_Y") * FT, x("feVelocity_ft_s_Z") * FT,
                x("eulerAngle_deg_Yaw"), x("eulerAngle_deg_Pitch"), x("eulerAngle_deg_Roll"),
                x("bodyAngularRateWrtEi_deg_s_Roll"), x("bodyAngularRateWrtEi_deg_s_Pitch"),
                x("bodyAngularRateWrtEi_deg_s_Yaw"),
            ]
    return rows


def nasa_axes(c, k):
    """rocketsim's sample k of columns c in QUANTITIES' units and NASA's axes."""
    deg = math.degrees
    return [
        c["alt_m"][k], c["lat_deg"][k], c["lon_deg"][k],
        c["v_north_m_s"][k], c["v_east_m_s"][k], c["v_down_m_s"][k],
        c["yaw_ned_deg"][k], c["pitch_ned_deg"][k], (c["roll_ned_deg"][k] + 90.0 + 180.0) % 360.0 - 180.0,
        deg(c["p_rad_s"][k]), deg(c["r_rad_s"][k]), -deg(c["q_rad_s"][k]),
    ]


def fly(times, overrides):
    """{fidelity: (all times, altitudes, speeds, {10-s time: values})}."""
    v = rocketsim.Vehicle.load(str(VEHICLE))
    if overrides:
        v = v.with_overrides(overrides)
    out = {}
    for fid in FIDELITIES:
        c = rocketsim.simulate(v, fid, at=times).columns
        t = list(c["time_s"])
        speed = [math.sqrt(c["v_north_m_s"][k] ** 2 + c["v_east_m_s"][k] ** 2 + c["v_down_m_s"][k] ** 2)
                 for k in range(len(t))]
        at = {round(s, 6): nasa_axes(c, t.index(s)) for s in times}
        out[fid] = (t, list(c["alt_m"]), speed, at)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=pathlib.Path, default=ROOT / "data" / "nesc")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    nasa = sim06()
    times = sorted(nasa)
    flights = {"declared": fly(times, None), "sim06_inputs": fly(times, SIM06_INPUTS)}

    with open(a.out / "atmos_17_comparison.csv", "w", newline="\n") as f:
        f.write("# scripts/atmos17_figure.py: rocketsim (data/nesc/atmos_17/vehicle.toml) beside NASA's "
                "SIM 06 every 10 s, in NASA's axes; speeds m/s, angles deg, rates deg/s\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["variant", "granularity", "time_s"]
                   + [f"{q}_{who}" for q in QUANTITIES for who in ("rocketsim", "sim06")])
        for variant, by_fid in flights.items():
            for fid, (_, _, _, at) in by_fid.items():
                for t in times:
                    pairs = [f"{x:.10g}" for q in range(len(QUANTITIES)) for x in (at[t][q], nasa[t][q])]
                    w.writerow([variant, fid, f"{t:g}"] + pairs)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(10, 9), sharex=True)
    styles = {"point-mass": ":", "rigid-body": "-", "multibody": "--"}
    nasa_speed = [math.sqrt(sum(x * x for x in nasa[t][3:6])) for t in times]
    for variant, colour in (("sim06_inputs", "tab:blue"), ("declared", "tab:orange")):
        for fid, (t, alt, speed, _) in flights[variant].items():
            label = f"rocketsim {fid}, {variant.replace('_', ' ')}"
            axes[0].plot(t, [h / 1000 for h in alt], styles[fid], color=colour, label=label)
            axes[1].plot(t, speed, styles[fid], color=colour, label=label)
    axes[0].plot(times, [nasa[t][0] / 1000 for t in times], "ko", label="NASA SIM 06")
    axes[1].plot(times, nasa_speed, "ko", label="NASA SIM 06")
    axes[0].set_ylabel("altitude above WGS84, km")
    axes[1].set_ylabel("Earth-relative speed, m/s")
    axes[1].set_xlabel("time from lift-off, s")
    axes[0].set_title("NESC Atmos_17, two-stage rocket to orbit: rocketsim against NASA's SIM 06")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out / "atmos_17.png", dpi=110)
    for variant, by_fid in flights.items():
        for fid, (_, _, _, at) in by_fid.items():
            e = at[times[-1]]
            n = nasa[times[-1]]
            print(f"{variant:13} {fid:10} 200 s: altitude {e[0]:.1f} m ({e[0] / n[0] - 1:+.3%}), "
                  f"speed {math.sqrt(sum(x * x for x in e[3:6])):.2f} m/s "
                  f"({math.sqrt(sum(x * x for x in e[3:6])) / math.sqrt(sum(x * x for x in n[3:6])) - 1:+.3%})")


if __name__ == "__main__":
    main()
