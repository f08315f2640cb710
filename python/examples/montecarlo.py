"""A short Monte Carlo campaign of the paper vehicle, and its summary.

    python python/examples/montecarlo.py [RUNS] [FIDELITY]

Flies RUNS (default 20) dispersed flights of the embedded paper vehicle with its campaign
(data/paper/campaign.toml) at FIDELITY (default point-mass) on every core, then prints the
mean and standard deviation of the cut-off time and of the vacuum impact point at cut-off.
The same rows come back from any executor, e.g. a Dask cluster::

    from dask.distributed import Client
    rows = rocketsim.montecarlo(runs=1000, executor=Client().get_executor())
"""

import sys
import time

import numpy as np

import rocketsim


def main(argv):
    runs = int(argv[1]) if len(argv) > 1 else 20
    fidelity = argv[2] if len(argv) > 2 else "point-mass"
    t0 = time.perf_counter()
    rows = rocketsim.montecarlo(runs=runs, seed=1, fidelity=fidelity)
    elapsed = time.perf_counter() - t0
    failed = [(int(k), why) for k, why in zip(rows["run"], rows["failure"]) if why]
    print(f"{runs} runs at {fidelity} in {elapsed:.1f} s, {len(failed)} stopped or failed")
    for k, why in failed:
        print(f"  run {k}: {why}")
    ok = np.isfinite(rows["cutoff_time_s"])
    print(f"{'':24} {'mean':>14} {'std':>12}")
    for name, label, unit in [
        ("cutoff_time_s", "cut-off time", "s"),
        ("cutoff_speed_m_s", "cut-off speed", "m/s"),
        ("cutoff_alt_m", "cut-off altitude", "m"),
        ("iip_lat_deg", "impact latitude", "deg"),
        ("iip_lon_deg", "impact longitude", "deg"),
    ]:
        x = rows[name][ok]
        print(f"{label + ' (' + unit + ')':24} {np.mean(x):14.6f} {np.std(x, ddof=1) if len(x) > 1 else 0.0:12.6f}")
    # The impact point's spread on the ground, km (a local flat-Earth approximation).
    lat, lon = rows["iip_lat_deg"][ok], rows["iip_lon_deg"][ok]
    if len(lat) > 1:
        north = np.radians(lat - lat.mean()) * 6371.0
        east = np.radians(lon - lon.mean()) * 6371.0 * np.cos(np.radians(lat.mean()))
        print(f"impact point spread: {np.std(north, ddof=1):.2f} km north-south, {np.std(east, ddof=1):.2f} km east-west")


if __name__ == "__main__":
    main(sys.argv)
