"""The paper flights' round-off floor: how far the stage-2 cut-off state moves when one
segment's dry mass is changed by 1 or 2 ulp in a copy of the paper vehicle.

Usage: python3 scripts/roundoff_floor.py target/release/rocketsim rigid-body 20
(any change to the code that is not bit-identical should be judged against this spread).
"""
import json, math, os, re, shutil, subprocess, sys, tempfile
binary, fid, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
src = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "paper")
def run(path):
    out = subprocess.run([binary, "run", path, "--fidelity", fid, "--json"], capture_output=True, check=True).stdout
    return json.loads(out)["cutoff"]
base = run(os.path.join(src, "vehicle.toml"))
lines = open(os.path.join(src, "vehicle.toml")).read().split("\n")
idx = [i for i, l in enumerate(lines) if re.match(r"dry_mass_kg = ", l)]
res = []
k = 0
for j in range(n):
    i = idx[j % len(idx)]
    steps = [1, -1, 2, -2][(j // len(idx)) % 4]
    x = float(lines[i].split("=")[1])
    y = x
    for _ in range(abs(steps)):
        y = math.nextafter(y, math.inf if steps > 0 else -math.inf)
    with tempfile.TemporaryDirectory() as d:
        shutil.copytree(src, d, dirs_exist_ok=True)
        l2 = list(lines); l2[i] = f"dry_mass_kg = {y!r}"
        open(os.path.join(d, "vehicle.toml"), "w").write("\n".join(l2))
        c = run(os.path.join(d, "vehicle.toml"))
    dr = math.dist(c["position_m"], base["position_m"]); dv = math.dist(c["velocity_m_s"], base["velocity_m_s"])
    res.append((dr, dv))
drs = sorted(r[0] for r in res); dvs = sorted(r[1] for r in res)
print(f"{fid}: {n} probes; dr median {drs[n//2]:.3f} max {drs[-1]:.3f} m; dv median {dvs[n//2]:.4f} max {dvs[-1]:.4f} m/s")
