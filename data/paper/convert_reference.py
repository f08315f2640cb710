#!/usr/bin/env python3
"""Transcribes the reconstructed paper vehicle (shared/reference) into rocketsim's format.

Run once by hand: `python3 data/paper/convert_reference.py ../shared/reference`. It writes
vehicle.toml and the CSV tables beside this script. Every number comes from the reference's
vehicle_params.json or its tables; nothing here is tuned. Coordinates are moved from the
reference's stack frame (origin at the core base) into each segment's own frame.
"""
import csv
import json
import math
import sys
from pathlib import Path

ref = Path(sys.argv[1] if len(sys.argv) > 1 else "../shared/reference")
out = Path(__file__).resolve().parent
p = json.loads((ref / "vehicle_params.json").read_text())
seg = p["segments"]


def read_csv(name):
    with open(ref / name) as f:
        return list(csv.DictReader(f))


def f(x):
    return repr(float(x))


def vec(v):
    return "[" + ", ".join(f(0.0 if abs(x) < 1e-9 else x) for x in v) + "]"


def sub(a, b):
    return [x - y for x, y in zip(a, b)]


origins = {
    "core": [0.0, 0.0, 0.0],
    "stage2": [seg["stage2"]["geometry"]["x_base_m"], 0.0, 0.0],
    "payload": [seg["payload"]["geometry"]["x_base_m"], 0.0, 0.0],
}
for k in range(1, 5):
    g = seg[f"booster_{k}"]["geometry"]
    origins[f"booster_{k}"] = [0.0, g["axis_y_m"], g["axis_z_m"]]
parents = {"core": None, "stage2": "core", "payload": "stage2"}
parents.update({f"booster_{k}": "core" for k in range(1, 5)})
order = ["core", "booster_1", "booster_2", "booster_3", "booster_4", "stage2", "payload"]

L = []
w = L.append
w("# The paper's two-stage rocket with four boosters (Multi-granularity Modeling of Variable")
w("# Structured Rocket based on Declarative Language), as reconstructed in shared/reference:")
w("# seven segments, stage 1 = core + four boosters (six identical engines), stage 2 with four")
w("# engines, a payload. Transcribed by convert_reference.py; every number is the reference's.")
w("# Coordinates: each segment's frame has its x along the vehicle axis toward the nose, its")
w("# origin at the segment's base on its own axis; `origin_m` places it in its parent's frame.")
w("")
w("[vehicle]")
w('name = "paper-two-stage-four-boosters"')
w('description = "The paper\'s two-stage rocket with four boosters (reconstructed reference vehicle)"')
w('payload_segment = "payload"')
w("")
w("[environment]")
w('earth = "wgs84"')
w("rotation = true")
w('gravity = "j2"')
w('atmosphere = "us76"')
w("")
w("[initial]")
w('kind = "launch-site"')
w(f"latitude_deg = {f(p['launch']['latitude_deg'])}")
w(f"longitude_deg = {f(p['launch']['longitude_deg'])}")
w(f"altitude_m = {f(p['launch']['altitude_m'])}")
w(f"azimuth_deg = {p['launch']['azimuth_deg']!r}")
w('epoch = "2008-06-01 12:00:00"  # the paper\'s Table 1 iniDate')
w("# Stage 1 ignites on the pad at -1 s and the vehicle is released at 0 s.")
w("hold_down = true")
w("")
w("[simulation]")
w("dt_s = 0.01")
w("start_s = -1.0")
w("end_s = 200.0")
w("record_interval_s = 0.1")
w("characterized_s = [30.0, 60.0, 90.0, 120.0]")
w("")
for name in order:
    s = seg[name]
    dmp = s["dry_mass_properties"]
    I = dmp["inertia_about_dry_cg_kg_m2"]
    o = origins[name]
    w(f"[segments.{name}]")
    if parents[name]:
        w(f'parent = "{parents[name]}"')
        w(f"origin_m = {vec(sub(o, origins[parents[name]]))}")
    w(f"dry_mass_kg = {f(dmp['mass_kg'])}")
    w(f"dry_cg_m = {vec(sub(dmp['cg_m'], o))}")
    w("dry_inertia_kg_m2 = { " + ", ".join(f"{k.lower()[1:]} = {f(0.0 if abs(I[k]) < 1e-6 else I[k])}" for k in ["Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz"]) + " }")
    w(f"length_m = {f(s['geometry']['length_m'])}")
    w(f"diameter_m = {f(s['geometry']['diameter_m'])}")
    w("")

for name in order:
    s = seg[name]
    if "tank" not in s:
        continue
    t = s["tank"]
    o = origins[name]
    w(f"[tanks.{name}]")
    w(f'segment = "{name}"')
    hold = "  # loaded, before the hold-down burn" if name != "stage2" else "  # loaded"
    w(f"propellant_kg = {f(s['mass']['propellant_loaded_kg'])}{hold}")
    w(f"density_kg_m3 = {f(t['bulk_density_kg_m3'])}")
    w(f"radius_m = {f(t['radius_m'])}")
    w(f"height_m = {f(t['height_m'])}")
    w(f"bottom_m = {vec(sub([t['x_bottom_m'], t['axis_y_m'], t['axis_z_m']], o))}")
    if "level_sensor_height_above_bottom_m" in t:
        w(f"level_sensor_m = {f(t['level_sensor_height_above_bottom_m'])}")
    w("")

p1 = seg["core"]["propulsion"]
p2 = seg["stage2"]["propulsion"]
w("[engine_types.stage1]")
w('thrust_table = "thrust_stage1.csv"')
w(f"nozzle_exit_area_m2 = {f(p1['nozzle_exit_area_per_engine_m2'])}")
w(f"gimbal_limit_deg = {f(p1['gimbal_limit_deg'])}")
w("")
w("[engine_types.stage2]")
w(f"thrust_vac_n = {f(p2['thrust_vac_per_engine_N'])}")
w(f"isp_vac_s = {f(p2['isp_vac_s'])}")
w(f"start_transient_s = {f(p2['start_transient_s'])}")
w(f"nozzle_exit_area_m2 = {f(p2['nozzle_exit_area_per_engine_m2'])}")
w('throttle_table = "throttle_stage2.csv"')
w(f"gimbal_limit_deg = {f(p2['gimbal_limit_deg'])}")
w("")
engines = []
for name, prefix, etype in [("core", "core", "stage1")] + [(f"booster_{k}", f"booster_{k}", "stage1") for k in range(1, 5)] + [("stage2", "stage2", "stage2")]:
    pr = seg[name]["propulsion"]
    for i, e in enumerate(pr["engines"]):
        ename = prefix if len(pr["engines"]) == 1 else f"{prefix}_{i + 1}"
        engines.append((ename, name))
        w(f"[engines.{ename}]")
        w(f'type = "{etype}"')
        w(f'segment = "{name}"')
        w(f'tank = "{name}"')
        gp = [0.0 if abs(x) < 1e-12 else x for x in sub(e["gimbal_point_m"], origins[name])]
        w(f"gimbal_point_m = {vec(gp)}")
        w("")
stage1_engines = [e for e, s in engines if s != "stage2"]
stage2_engines = [e for e, s in engines if s == "stage2"]

a = p["aerodynamics"]
all_segs = "[" + ", ".join(f'"{s}"' for s in order) + "]"
w("# Equivalent aerodynamics of the two flying configurations (reference README §6).")
w("[aero.full]")
w(f"stacks = [{all_segs}]")
w('acts_on = "core"')
w(f"reference_area_m2 = {f(a['S_ref_m2'])}")
w(f"reference_length_m = {f(a['L_ref_m'])}")
w('table = "aero_full.csv"')
w("")
w("[aero.upper]")
w('stacks = [["stage2", "payload"]]')
w('acts_on = "stage2"')
w(f"reference_area_m2 = {f(a['S_ref_m2'])}")
w(f"reference_length_m = {f(a['L_ref_m'])}")
w('table = "aero_upper.csv"')
w("")
w("# Spent bodies tumble: drag only, on the mean projected area (surface / 4).")
w("[aero.tumbling_core]")
w('kind = "tumbling"')
w('stacks = [["core"]]')
w(f"reference_area_m2 = {f(seg['core']['tumbling_aero_after_separation']['reference_area_m2'])}")
w('table = "aero_tumbling.csv"')
w("")
w("[aero.tumbling_booster]")
w('kind = "tumbling"')
w("stacks = [" + ", ".join(f'["booster_{k}"]' for k in range(1, 5)) + "]")
w(f"reference_area_m2 = {f(seg['booster_1']['tumbling_aero_after_separation']['reference_area_m2'])}")
w('table = "aero_tumbling.csv"')
w("")
for k in range(1, 5):
    w(f"[joints.core_booster_{k}]")
    w(f'between = ["core", "booster_{k}"]')
    w('device = "explosive-bolts"')
    w("")
w("[joints.core_stage2]")
w('between = ["core", "stage2"]')
w('device = "explosive-bolts"')
w("")
w("[joints.stage2_payload]")
w('between = ["stage2", "payload"]')
w('device = "explosive-bolts"')
w("")
w("[computer]")
w("cycle_s = 0.02")
w("")
w("[computer.guidance]")
w('pitch_program = "pitch_program.csv"')
w("")
tl = p["timeline_s"]
q = lambda xs: "[" + ", ".join(f'"{x}"' for x in xs) + "]"
w("# The paper's timeline (Table 1 and reference README §3).")
w("[[sequence]]")
w('name = "stage1_ignition"')
w(f"at_s = {f(tl['stage1_ignition_on_pad_s'])}")
w('note = "stage-1 ignition on the pad, 1 s start transient (hold-down)"')
w(f"ignite = {q(stage1_engines)}")
w("")
w("[[sequence]]")
w('name = "liftoff"')
w(f"at_s = {f(tl['liftoff_release_s'])}")
w('note = "release of the hold-down at full thrust"')
w("release = true")
w("")
w("[[sequence]]")
w('name = "stage1_cutoff"')
w("when = { level_sensor = " + q(["core"] + [f"booster_{k}" for k in range(1, 5)]) + " }")
w('note = "exhausted cut-off: a stage-1 tank level fell to its sensor"')
w(f"cutoff = {q(stage1_engines)}")
w("")
w("[[sequence]]")
w('name = "stage1_separation"')
w(f"at_s = {f(tl['stage1_and_booster_separation_s'])}")
w('note = "core and booster separation (Table 1 time_stage1_sep)"')
w("separate = " + q([f"core_booster_{k}" for k in range(1, 5)] + ["core_stage2"]))
w("")
w("[[sequence]]")
w('name = "stage2_ignition"')
w(f"at_s = {f(tl['stage2_ignition_s'])}")
w('note = "stage-2 ignition (Table 1 time_stage2_start), 1 s start transient"')
w(f"ignite = {q(stage2_engines)}")
w("")
w("[[sequence]]")
w('name = "stage2_cutoff"')
w(f"at_s = {f(tl['stage2_cutoff_s'])}")
w('note = "stage-2 cut-off at the paper\'s computed guidance time 120.043 s"')
w(f"cutoff = {q(stage2_engines)}")
w("end = true")
w("")
w("[reference]")
w('table = "paper_table2.csv"')
w('source = "paper Std"')
w('note = "The reference vehicle flies in the launch plane (yaw 0); the published Z and Vz contain out-of-plane motion no in-plane flight gives, so they differ by up to 4.3 % and 9.3 % (shared/reference/README.md §5)."')
(out / "vehicle.toml").write_text("\n".join(L) + "\n")

# Tables, with units in the headers.
thr = read_csv("thrust1_engine.csv")
with open(out / "thrust_stage1.csv", "w") as fo:
    fo.write("# One stage-1 engine (all six are identical): vacuum thrust and mass flow against burn time,\n")
    fo.write("# 1 s linear start transient included (reference thrust1_engine.csv).\n")
    fo.write("burn_time_s,thrust_vac_N,mass_flow_kg_s\n")
    for r in thr:
        fo.write(f"{r['burn_time_s']},{r['thrust_vac_N']},{r['mass_flow_kg_s']}\n")
with open(out / "throttle_stage2.csv", "w") as fo:
    fo.write("# Stage-2 throttle: fraction of rated vacuum thrust against flight time (reference throttle2.csv).\n")
    fo.write("time_s,throttle\n")
    for r in read_csv("throttle2.csv"):
        fo.write(f"{r['time_s']},{r['throttle']}\n")
with open(out / "pitch_program.csv", "w") as fo:
    fo.write("# Pitch program in the launch frame against flight time (reference pitch_program.csv).\n")
    fo.write("time_s,pitch_deg\n")
    for r in read_csv("pitch_program.csv"):
        fo.write(f"{r['time_s']},{r['pitch_deg']}\n")

cd = read_csv("cd_mach.csv")
an = read_csv("aero_normal.csv")


def interp(rows, col, m):
    xs = [float(r["mach"]) for r in rows]
    ys = [float(r[col]) for r in rows]
    if m <= xs[0]:
        return ys[0]
    if m >= xs[-1]:
        return ys[-1]
    for i in range(1, len(xs)):
        if m <= xs[i]:
            s = (m - xs[i - 1]) / (xs[i] - xs[i - 1])
            return ys[i - 1] + s * (ys[i] - ys[i - 1])


# The two reference tables have different Mach grids; on the union of both grids linear
# interpolation reproduces each piecewise-linear curve exactly.
grid = sorted({float(r["mach"]) for r in cd} | {float(r["mach"]) for r in an})
x2 = seg["stage2"]["geometry"]["x_base_m"]
for cfg, cdcol, shift, acts in [("full", "cd_full_stack", 0.0, "core"), ("upper", "cd_upper_stack", x2, "stage2")]:
    with open(out / f"aero_{cfg}.csv", "w") as fo:
        fo.write(f"# {cfg} configuration: axial force, normal-force slope, centre of pressure (in the {acts} frame)\n")
        fo.write("# and pitch damping against Mach, on S_ref = 8.8141 m2, L_ref = 3.35 m (reference cd_mach.csv, aero_normal.csv).\n")
        fo.write("mach,ca,cn_alpha_per_rad,x_cp_m,cmq_per_rad\n")
        for m in grid:
            fo.write(
                f"{m:.3f},{interp(cd, cdcol, m):.6f},{interp(an, f'cn_alpha_{cfg}_per_rad', m):.5f},"
                f"{interp(an, f'x_cp_{cfg}_m', m) - shift:.4f},{interp(an, f'cmq_{cfg}_per_rad', m):.4f}\n"
            )
tum = p["aerodynamics"]["tumbling"]
with open(out / "aero_tumbling.csv", "w") as fo:
    fo.write("# Tumbling spent body: drag coefficient on the mean projected area against Mach (reference README §6).\n")
    fo.write("mach,ca\n")
    for m, c in zip(tum["cd_mach"], tum["cd"]):
        fo.write(f"{m},{c}\n")
with open(out / "paper_table2.csv", "w") as fo:
    fo.write((ref / "paper_table2.csv").read_text())
print("wrote", out)
