#!/usr/bin/env python3
"""Writes the tables of NASA's two-stage rocket to orbit (NESC check case Atmos_17) that
vehicle.toml names, from the numbers of NASA's model files, which are quoted below by their
DAVE-ML variable names.

Source: the public repository nasa/simupy-flight, commit 70754e6,
NESC_data/All_models/two-stage_package/ (twostage_aero.dml Rev A 2014-03-27, twostage_prop.dml
Rev A 2014-03-27, twostage_inertia.dml, README.html). Standard library only:

    python3 data/nesc/atmos_17/tables.py        # rewrites the CSVs beside this file

Frames: NASA measures stations aft of the nose (vrs, "vehicle reference system"); rocketsim's
segments measure x forward from their base. Stage 1 spans 10-35 m aft of the nose (its base at
35 m), stage 2 with the payload 0-10 m (its base at 10 m): x_stage1 = 35 - vrs,
x_stage2 = 10 - vrs.
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))

# twostage_inertia.dml: every property is linear in the stage's fuel fraction f between its
# "burnout" (f = 0) and "ignite" (f = 1) values (MathML of XMASS, vrsPositionOfCM_X, XIXX, XIYY;
# XIZZ = 1.0 * XIYY; XIXY = XIZX = XIYZ = 0). Stage 1's values are the whole stack's
# (stagedFlag = 0), stage 2's the stack after staging (stage 2 with the payload).
STG1_IGNITE = dict(m=314000.0, x=16.91879, ixx=353250.0, iyy=33501637.473461)   # stg1ignite*, vrsStg1igniteXCG
STG1_BURNOUT = dict(m=134000.0, x=9.421642, ixx=150750.0, iyy=10886636.572139)  # stg1burnout*, vrsStg1burnoutXCG
STG2_IGNITE = dict(m=99000.0, x=4.79798, ixx=111375.0, iyy=941063.762626)       # stg2ignite*, vrsStg2igniteXCG
STG2_BURNOUT = dict(m=19000.0, x=3.947368, ixx=21375.0, iyy=212384.868421)      # stg2burnout*, vrsStg2burnoutXCG
STG1_MAX_FUEL = 180000.0  # stg1maxFuel, kg
STG2_MAX_FUEL = 80000.0   # stg2maxFuel, kg

# twostage_prop.dml: constant thrust while the stage fires, mass flow thrust/(isp * 9.8066)
# (MathML of mdot: NASA's g0 is 9.8066, not the standard 9.80665).
STG1_THRUST, STG1_ISP = 17.0e6, 360.0   # stg1maxThrust N, stg1isp s
STG2_THRUST, STG2_ISP = 5.0e6, 390.0    # stg2maxThrust N, stg2isp s
NASA_G0 = 9.8066

# Rows of stage 1's own table (see mass_stage1.csv's header for why it is not two rows).
STAGE1_ROWS = 361


def linear(a, b, consumed, fuel):
    """NASA's rule: burnout + (ignite - burnout) * f with f = 1 - consumed / fuel."""
    f = 1.0 - consumed / fuel
    return {k: b[k] + (a[k] - b[k]) * f for k in a}


def fmt(x):
    return "%.15g" % x


def write(name, header_lines, columns, rows):
    with open(os.path.join(HERE, name), "w", newline="\n") as out:
        for line in header_lines:
            out.write(f"# {line}\n")
        out.write(",".join(columns) + "\n")
        for row in rows:
            out.write(",".join(fmt(v) for v in row) + "\n")


MASS_COLUMNS = ["consumed_kg", "mass_kg", "cg_x_m", "cg_y_m", "cg_z_m",
                "ixx_kg_m2", "iyy_kg_m2", "izz_kg_m2"]


def stage2_rows():
    rows = []
    for consumed in (0.0, STG2_MAX_FUEL):
        p = linear(STG2_IGNITE, STG2_BURNOUT, consumed, STG2_MAX_FUEL)
        rows.append([consumed, p["m"], 10.0 - p["x"], 0.0, 0.0, p["ixx"], p["iyy"], p["iyy"]])
    return rows


def stage1_rows():
    """Stage 1 alone (its structure and propellant) = the stack minus stage 2, full.

    While stage 1 burns stage 2 keeps its ignition values, so stage 1's mass is the stack's
    minus 99 000 kg, its centre of mass where the stack's first moment puts it, its inertia
    the stack's less stage 2's carried by the parallel-axis theorem. Those are not linear in
    the consumption (a quotient and squares of linear functions), so they are tabulated.
    """
    s2 = STG2_IGNITE
    rows = []
    for k in range(STAGE1_ROWS):
        consumed = STG1_MAX_FUEL * k / (STAGE1_ROWS - 1)
        p = linear(STG1_IGNITE, STG1_BURNOUT, consumed, STG1_MAX_FUEL)
        m1 = p["m"] - s2["m"]
        x1 = (p["m"] * p["x"] - s2["m"] * s2["x"]) / m1
        ixx1 = p["ixx"] - s2["ixx"]
        iyy1 = p["iyy"] - (s2["iyy"] + s2["m"] * (s2["x"] - p["x"]) ** 2) - m1 * (x1 - p["x"]) ** 2
        rows.append([consumed, m1, 35.0 - x1, 0.0, 0.0, ixx1, iyy1, iyy1])
    return rows


def thrust_rows(thrust, isp, fuel):
    flow = thrust / (isp * NASA_G0)
    # The table runs well past the burn so that depletion, not the table, ends it.
    return [[0.0, thrust, flow], [2.0 * fuel / flow, thrust, flow]]


# twostage_aero.dml, linear 1-D tables, held at their ends (extrapolate="neither"):
ALPHA1 = [-10.0, -8.0, -6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0, 8.0, 10.0]   # breakpoints ALPHA1, deg
CL_TABLE = [-1.6, -1.0, -0.73, -0.49, -0.24, 0.0, 0.24, 0.49, 0.73, 1.0, 1.6]  # CL_table
CD_TABLE = [0.48, 0.38, 0.31, 0.25, 0.23, 0.21, 0.23, 0.25, 0.31, 0.38, 0.48]  # CD_table (of alphaT)
ALPHA2 = [-20.0, 0.0, 20.0]                                                    # ALPHA2, deg
CM_TABLE = [0.6, 0.0, -0.6]                                                    # Cm_table
# CYtable against BETA1 (+-10 deg) is piecewise linear, -0.12 per deg within +-2 deg;
# Cn_table against BETA2 is linear, +0.6 at 20 deg.
CY_SLOPE_PER_DEG = -0.24 / 2.0
CN_SLOPE_PER_DEG = 0.6 / 20.0


def lerp(x, xs, ys):
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    for i in range(len(xs) - 1):
        if xs[i] <= x <= xs[i + 1]:
            return ys[i] + (ys[i + 1] - ys[i]) * (x - xs[i]) / (xs[i + 1] - xs[i])
    raise ValueError(x)


def aero_rows():
    # One grid holding every breakpoint of both alpha tables; the Mach axis is a dummy
    # (NASA's model has none), two equal rows so the table spans every Mach number.
    alphas = sorted(set(ALPHA1 + ALPHA2))
    # rocketsim's body y is NASA's -z and its z NASA's +y (body y up in the pitch plane):
    # the side force along +z is C_Y, a positive yawing moment about +y is -C_n.
    cs = CY_SLOPE_PER_DEG * 180.0 / math.pi
    my = -CN_SLOPE_PER_DEG * 180.0 / math.pi
    rows = []
    for mach in (0.0, 40.0):
        for a in alphas:
            rows.append([mach, a, lerp(abs(a), ALPHA1, CD_TABLE), lerp(a, ALPHA1, CL_TABLE),
                         lerp(a, ALPHA2, CM_TABLE), cs, my])
    return rows


def main():
    src = "nasa/simupy-flight@70754e6 NESC_data/All_models/two-stage_package/"
    write("mass_stage1.csv", [
        f"Stage 1 of NASA's two-stage rocket (Atmos_17) without stage 2: {src}twostage_inertia.dml.",
        "The stack's mass, centre of mass and inertia, linear in stage 1's fuel fraction between",
        "stg1ignite* and stg1burnout*, less stage 2 at its ignition values (stg2ignite*,",
        "vrsStg2igniteXCG) by the parallel-axis theorem: not linear in the consumption, so",
        f"tabulated at {STAGE1_ROWS} rows (500 kg apart); the stack rocketsim composes from this",
        "and mass_stage2.csv is NASA's to within the interpolation's error (tests/validation.rs).",
        "Written by tables.py. Segment frame: x forward from stage 1's base, 35 m aft of the nose.",
    ], MASS_COLUMNS, stage1_rows())
    write("mass_stage2.csv", [
        f"Stage 2 with the payload (Atmos_17): {src}twostage_inertia.dml, linear in stage 2's",
        "fuel fraction between stg2ignite* and stg2burnout* (two rows are NASA's rule exactly).",
        "Written by tables.py. Segment frame: x forward from stage 2's base, 10 m aft of the nose.",
    ], MASS_COLUMNS, stage2_rows())
    for stage, (thrust, isp, fuel) in {1: (STG1_THRUST, STG1_ISP, STG1_MAX_FUEL),
                                       2: (STG2_THRUST, STG2_ISP, STG2_MAX_FUEL)}.items():
        write(f"thrust_stage{stage}.csv", [
            f"Stage {stage} (Atmos_17): {src}twostage_prop.dml, thrust stg{stage}maxThrust, mass flow",
            f"stg{stage}maxThrust / (stg{stage}isp * 9.8066), constant, no pressure term. Written by tables.py.",
        ], ["burn_time_s", "thrust_vac_N", "mass_flow_kg_s"], thrust_rows(thrust, isp, fuel))
    write("aero.csv", [
        f"Atmos_17 aerodynamics, wind axes: {src}twostage_aero.dml. cd0 = CD_table(|alpha|)",
        "(alphaT at beta = 0), cl0 = CL_table(alpha), mz0 = Cm_table(alpha) about the moment",
        "reference centre (+ nose up); cs_beta = CYtable's slope within +-2 deg, my_beta = -Cn_table's",
        "slope (rocketsim's yaw axis is NASA's -z). No Mach dependence, no damping. Written by tables.py.",
    ], ["mach", "alpha_deg", "cd0", "cl0", "mz0", "cs_beta_per_rad", "my_beta_per_rad"], aero_rows())


if __name__ == "__main__":
    main()
