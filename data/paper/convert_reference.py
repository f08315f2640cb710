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
w("# Still air, as the paper flew; declared so that a campaign can disperse it.")
w("[environment.wind]")
w("speed_m_s = 0.0")
w("from_deg = 270.0")
w("")
w("# The flight envelope: beyond it the run stops with an error event (a design choice of this")
w("# file; the nominal flight stays below 5° of incidence and 3°/s). The incidence is checked")
w("# above 20 kPa, where it loads the structure (a 20 m/s wind at lift-off speeds gives more).")
w("[limits]")
w("max_alpha_deg = 10.0")
w("alpha_above_q_pa = 20000.0")
w("max_rate_deg_s = 10.0")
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
w("end_s = 900.0")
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
        # The boosters steer stage 1 and the four stage-2 engines steer stage 2; the core
        # engines are fixed (the paper swings the boosters' engines over the 458 bus).
        if name.startswith("booster"):
            w('servo = "stage1_tvc"')
        elif name == "stage2":
            w('servo = "stage2_tvc"')
        w("")
stage1_engines = [e for e, s in engines if s != "stage2"]
stage2_engines = [e for e, s in engines if s == "stage2"]

# --- Buses (the paper names a MIL-STD-1553B bus between the computer, the inertial groups, the
# servos and the sequencer, and a "458" bus that gives the boosters their swing angles and the
# height; addresses, rates and scalings are this file's choices). One minor frame is one
# computer cycle (20 ms); every terminal is polled in every minor frame.
w("[buses.main]")
w('kind = "mil-std-1553b"')
w("minor_frames = 1")
w("response_us = 8.0")
w("intermessage_gap_us = 4.0")
for name, rt, what in (
    ("imu1", 1, 'imu = "imu_stage1"'),
    ("imu2", 2, 'imu = "imu_stage2"'),
    ("servo2", 3, 'engines = ["stage2_1", "stage2_2", "stage2_3", "stage2_4"]'),
    ("sequencer", 4, "sequencer = true"),
):
    w(f"[buses.main.terminals.{name}]")
    w(f"rt = {rt}")
    w(what)
w("")
w("[buses.link458]")
w('kind = "serial-458"')
w("baud = 115200.0")
w("data_bits = 8")
w('parity = "odd"')
w("stop_bits = 1")
w("source = 1")
w("destination = 2")
w('engines = ["booster_1", "booster_2", "booster_3", "booster_4"]')
w("")
w("# Fixed-point scaling on the buses: the IMU counts are their quanta; swing angles 1e-4 rad")
w("# (0.0057°, a 16-bit word covers ±3.3 rad); height 4 m over 0..262 km.")
w("[scaling]")
w("delta_v = { lsb = 1.0e-4, signed = true, bits = 16 }")
w("delta_theta = { lsb = 1.0e-7, signed = true, bits = 16 }")
w("gimbal = { lsb = 1.0e-4, signed = true, bits = 16 }")
w("height = { lsb = 4.0, signed = false, bits = 16 }")
w("")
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
# Separation devices. The paper names only "separation devices" whose joints are switched
# off; the hardware below is this file's choice, modelled on strap-on practice: bolts cut at the
# command, then small solid motors push the spent part clear. Neither the rockets nor the
# clearance checks touch the vehicle proper (they all sit on the departing part), so the
# trajectory of Table 2 is unchanged.
# Boosters: two motors per booster, at the nose and the tail, pushing radially outward and
# canted 15° forward (their plumes clear the core), 2 x 10 kN for 0.5 s: about 4 m/s apart.
outward = {1: [0.0, 1.0, 0.0], 2: [0.0, 0.0, 1.0], 3: [0.0, -1.0, 0.0], 4: [0.0, 0.0, -1.0]}
for k in range(1, 5):
    w(f"[joints.core_booster_{k}]")
    w(f'between = ["core", "booster_{k}"]')
    w('device = "separation-rockets"')
    w("clearance_m = 0.5")
    w("clearance_window_s = 3.0")
    for x in (8.5, 0.5):
        w(f"[[joints.core_booster_{k}.rockets]]")
        w(f"at_m = [{x}, 0.0, 0.0]")
        w(f"direction = {outward[k]}")
        w("cant_deg = 15.0")
        w('thrust_table = "booster_separation_motor.csv"')
    w("")
# Stage 1 / stage 2: four retro-rockets on the top of the spent core back it away from
# stage 2 before stage 2 ignites (0.9 s later): 4 x 8 kN for 1 s, about 6 m/s.
w("[joints.core_stage2]")
w('between = ["core", "stage2"]')
w('device = "separation-rockets"')
w('rockets_on = "core"')
w("clearance_m = 1.0")
w("clearance_window_s = 5.0")
for y, z in ((1.5, 0.0), (0.0, 1.5), (-1.5, 0.0), (0.0, -1.5)):
    w("[[joints.core_stage2.rockets]]")
    w(f"at_m = [10.0, {y}, {z}]")
    w("direction = [-1.0, 0.0, 0.0]")
    w('thrust_table = "retro_motor.csv"')
w("")
# Payload: the stage-2 retro-rockets back the spent stage away from the payload (the paper's
# flight ends at stage-2 cut-off, before this separation; it is declared for later use).
w("[joints.stage2_payload]")
w('between = ["stage2", "payload"]')
w('device = "separation-rockets"')
w('rockets_on = "stage2"')
w("clearance_m = 1.0")
w("clearance_window_s = 10.0")
for y in (1.5, -1.5):
    w("[[joints.stage2_payload.rockets]]")
    w(f"at_m = [9.5, {y}, 0.0]")
    w("direction = [-1.0, 0.0, 0.0]")
    w('thrust_table = "payload_retro_motor.csv"')
w("")
# --- Avionics (none of it is in the paper's published data; every value below is a design
# choice of this file, explained where it is made).
w("# Inertial measurement groups: one on the first core, one in the stage-2 forward bay. Small")
w("# uniform noise (the paper's choice of distribution), no bias: a navigation-grade unit.")
for imu, segname, at in [("imu_stage1", "core", [5.0, 0.0, 0.0]), ("imu_stage2", "stage2", [9.0, 0.0, 0.0])]:
    w(f"[sensors.{imu}]")
    w('kind = "imu"')
    w(f'segment = "{segname}"')
    w(f"at_m = {vec(at)}")
    w('noise = "uniform"')
    w("accel_noise_m_s_sqrt_s = 1.0e-4")
    # Declared at zero so that a campaign can disperse them element by element.
    w("accel_bias_m_s2 = [0.0, 0.0, 0.0]")
    w("gyro_bias_rad_s = [0.0, 0.0, 0.0]")
    w("alignment_error_rad = [0.0, 0.0, 0.0]")
    w("accel_quantum_m_s = 1.0e-4")
    w("gyro_noise_rad_sqrt_s = 1.0e-6")
    w("gyro_quantum_rad = 1.0e-7")
    w("")
w("# Gimbal servos: 5 Hz, ζ 0.7, 20°/s, limited at the engine's gimbal limit.")
for sv, lim in [("stage1_tvc", p1["gimbal_limit_deg"]), ("stage2_tvc", p2["gimbal_limit_deg"])]:
    w(f"[servos.{sv}]")
    w("natural_frequency_rad_s = 31.4")
    w("damping = 0.7")
    w("rate_limit_deg_s = 20.0")
    w(f"limit_deg = {f(lim)}")
    w("")
w("[computer]")
w("cycle_s = 0.02")
w('imu = "imu_stage1"')
w("")
w("[computer.guidance]")
w('pitch_program = "pitch_program.csv"')
w("# Perturbation guidance (stage 2): k from `rocketsim guidance design data/paper/vehicle.toml`.")
w('cutoff_gains = "cutoff_gains.csv"')
w(f"nominal_cutoff_s = {f(tl_cut := p['timeline_s']['stage2_cutoff_s'])}")
w("# Lateral guidance in stage 2: yaw steered on the predicted impact cross-range. With")
w("# ∂H/∂vz ≈ 521 s and ~35 m/s² of thrust acceleration, 1e-5 rad/m closes the loop in ~5 s.")
w("lateral_gains = [1.0e-5, 0.0]")
w('lateral_nominal = "lateral_nominal.csv"')
w("lateral_from_s = 66.0")
w("")
w("[computer.control]")
w('gains = "control_gains.csv"')
w("filter_tau_s = 0.02")
w("")
def cluster(engs):
    """Allocation of a centred cluster (closed form of allocation_from_geometry): δz = u_pitch,
    δy = u_yaw, roll shared in proportion to the radius."""
    pos = []
    for ename, segname in engs:
        e = [x for x in seg[segname]["propulsion"]["engines"]]
        idx = 0 if len(e) == 1 else int(ename.rsplit("_", 1)[1]) - 1
        g = e[idx]["gimbal_point_m"]
        pos.append((g[1], g[2]))
    rs = [math.hypot(y, z) for y, z in pos]
    c = sum(rs) / sum(r * r for r in rs)
    rows = []
    for (y, z) in pos:
        rows.append([0.0, 1.0, y * c])
        rows.append([1.0, 0.0, z * c])
    return rows
booster_engines = [(e, sname) for e, sname in engines if sname.startswith("booster")]
stage2_list = [(e, sname) for e, sname in engines if sname == "stage2"]
w("# The paper's synthetic controller: channel commands (pitch, yaw, roll) to each engine's")
w("# swing angles (rows δy, δz per engine). Centred clusters: δz = u_pitch, δy = u_yaw, roll")
w("# by tangential swings.")
for phase, engs in [("stage1", booster_engines), ("stage2", stage2_list)]:
    w(f"[computer.allocation.{phase}]")
    w("engines = " + "[" + ", ".join(f'"{e}"' for e, _ in engs) + "]")
    w("matrix = [")
    for row in cluster(engs):
        w("  " + vec([0.0 if abs(x) < 1e-15 else x for x in row]) + ",")
    w("]")
    w("")
w("# Cold-gas attitude hold for the coast between stage-1 cut-off and stage-2 thrust build-up,")
w("# when the stack is statically unstable and has no thrust to steer with (reference README §6):")
w("# ωn ≈ 3 rad/s on the upper stack (I ≈ 3.1e6 kg·m²), 2 rad/s on the spent full stack, so that")
w("# it follows the program's kinks of the coast; saturating at 50 kN·m (roll) and 500 kN·m.")
w("[computer.rcs]")
w("kp_n_m_per_rad = [1.0e6, 3.0e7, 3.0e7]")
w("kd_n_m_s_per_rad = [1.0e6, 2.4e7, 2.4e7]")
w("max_torque_n_m = [5.0e4, 5.0e5, 5.0e5]")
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
w("rcs = true")
w("")
w("[[sequence]]")
w('name = "stage1_separation"')
w(f"at_s = {f(tl['stage1_and_booster_separation_s'])}")
w('note = "core and booster separation (Table 1 time_stage1_sep)"')
w("separate = " + q([f"core_booster_{k}" for k in range(1, 5)] + ["core_stage2"]))
w('switch_imu = "imu_stage2"')
w("")
w("[[sequence]]")
w('name = "stage2_ignition"')
w(f"at_s = {f(tl['stage2_ignition_s'])}")
w('note = "stage-2 ignition (Table 1 time_stage2_start), 1 s start transient"')
w(f"ignite = {q(stage2_engines)}")
w("")
w("[[sequence]]")
w('name = "stage2_tvc_authority"')
w('after = "stage2_ignition"')
w(f"delay_s = {f(p2['start_transient_s'])}")
w('note = "stage-2 thrust built up: the engines steer, the reaction control stops"')
w("rcs = false")
w("")
w("[[sequence]]")
w('name = "stage2_cutoff"')
w("when = { guidance_cutoff = true }")
w('note = "perturbation-guidance cut-off: J = k·(r, v) reached its nominal value (the paper computed 120.043 s)"')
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
    fo.write("# 1 s linear start transient included (reference thrust1_engine.csv), held 5 s past the\n# reference's end for dispersed burns.\n")
    fo.write("burn_time_s,thrust_vac_N,mass_flow_kg_s\n")
    for r in thr:
        fo.write(f"{r['burn_time_s']},{r['thrust_vac_N']},{r['mass_flow_kg_s']}\n")
    # The reference table ends at the nominal burn; a dispersed engine (a lower thrust and
    # flow, more propellant) burns a few seconds longer, at the same steady thrust.
    last = thr[-1]
    fo.write(f"{float(last['burn_time_s']) + 5.0:.2f},{last['thrust_vac_N']},{last['mass_flow_kg_s']}\n")
# Separation motors (design choices of this file, see the joints): thrust against time since
# the separation command, with 50 ms ignition and tail-off ramps.
for name, thrust, burn in (("booster_separation_motor", 10000.0, 0.5), ("retro_motor", 8000.0, 1.0), ("payload_retro_motor", 2000.0, 1.0)):
    with open(out / f"{name}.csv", "w") as fo:
        fo.write(f"# Separation motor: {thrust:g} N for {burn:g} s (a design choice of convert_reference.py).\n")
        fo.write("burn_time_s,thrust_N\n")
        for t, th in ((0.0, 0.0), (0.05, thrust), (burn - 0.05, thrust), (burn, 0.0)):
            fo.write(f"{t:g},{th:g}\n")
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
    fo.write("mach,cd\n")
    for m, c in zip(tum["cd_mach"], tum["cd"]):
        fo.write(f"{m},{c}\n")
# Attitude-control gains, scheduled on the nominal mass properties (reference
# mass_properties_nominal.csv). Per channel the loop θ̈ = −b·(a0 θ + a1 θ̇) + a θ is placed at
# ωn, ζ: a0 = (ωn² + a)/b, a1 = 2ζωn/b, with b the control moment per rad of channel command
# over the inertia (n engines of thrust F: pitch/yaw n·F·l / I_yy with l the lever from the
# gimbal plane to the centre of mass; roll F·Σr / I_xx) and a the aerodynamic instability
# q·S·CNα·(x_cp − x_cg)/I_yy from an approximate dynamic-pressure profile of the nominal flight
# (peak 85.3 kPa at 37.5 s, 13.6 kPa at stage-1 cut-off, reference README §7).
mp = read_csv("mass_properties_nominal.csv")
def at_t(rows, key, t):
    ts = [float(r["t_s"]) for r in rows]
    for i in range(len(ts) - 1):
        if ts[i] <= t <= ts[i + 1]:
            u = (t - ts[i]) / (ts[i + 1] - ts[i]) if ts[i + 1] > ts[i] else 0.0
            return float(rows[i][key]) * (1 - u) + float(rows[i + 1][key]) * u
    return float(rows[-1][key]) if t > ts[-1] else float(rows[0][key])
q_nodes = [(0, 0), (10, 8e3), (20, 35e3), (30, 70e3), (37.5, 85.3e3), (45, 72e3), (50, 55e3), (55, 35e3),
           (60, 19e3), (62.73, 13.6e3), (65, 11e3), (70, 6e3), (80, 2e3), (90, 2e2), (100, 0), (140, 0)]
def q_at(t):
    for (t0, q0), (t1, q1) in zip(q_nodes, q_nodes[1:]):
        if t0 <= t <= t1:
            return q0 + (q1 - q0) * (t - t0) / (t1 - t0)
    return 0.0
thr2 = read_csv("throttle2.csv")
def throttle(t):
    ts = [float(r["time_s"]) for r in thr2]
    vs = [float(r["throttle"]) for r in thr2]
    if t <= ts[0]:
        return vs[0]
    for i in range(len(ts) - 1):
        if ts[i] <= t <= ts[i + 1]:
            return vs[i] + (vs[i + 1] - vs[i]) * (t - ts[i]) / (ts[i + 1] - ts[i])
    return vs[-1]
S = a["S_ref_m2"]
x2 = seg["stage2"]["geometry"]["x_base_m"]
with open(out / "control_gains.csv", "w") as fo:
    fo.write("# Attitude-control gains against flight time, designed by convert_reference.py (see there):\n")
    fo.write("# stage 1 (boosters' engines) ωn 2.5 rad/s, stage 2 ωn 2.0 rad/s, roll ωn 3.0 rad/s, ζ 0.7.\n")
    fo.write("time_s,a0_pitch,a1_pitch_s,a0_yaw,a1_yaw_s,a0_roll,a1_roll_s\n")
    for t in [0.0, 10.0, 20.0, 30.0, 37.5, 45.0, 50.0, 55.0, 60.0, 62.73, 65.0, 70.0, 80.0, 90.0, 100.0, 110.0, 120.0, 132.0]:
        xcg, iyy, ixx = at_t(mp, "x_cg_m", t), at_t(mp, "Iyy_kgm2", t), at_t(mp, "Ixx_kgm2", t)
        if t <= 62.73:
            wn, n, F, l, rsum = 2.5, 4, p1["thrust_sl_per_engine_N"] * 0.5 + p1["thrust_vac_per_engine_N"] * 0.5, xcg, 4 * 2.8
            cna, xcp = 6.3, 15.65
        else:
            wn, n, F, l, rsum = 2.0, 4, p2["thrust_vac_per_engine_N"] * throttle(t), xcg - x2, 4 * 1.0
            cna, xcp = 2.3, 29.2
        b = n * F * l / iyy
        aero = q_at(t) * S * cna * (xcp - xcg) / iyy
        b_roll = F * rsum / ixx
        a0, a1 = (wn * wn + aero) / b, 2 * 0.7 * wn / b
        r0, r1 = 3.0 ** 2 / b_roll, 2 * 0.7 * 3.0 / b_roll
        fo.write(f"{t},{a0:.5f},{a1:.5f},{a0:.5f},{a1:.5f},{r0:.5f},{r1:.5f}\n")
with open(out / "paper_table2.csv", "w") as fo:
    fo.write((ref / "paper_table2.csv").read_text())
print("wrote", out)
