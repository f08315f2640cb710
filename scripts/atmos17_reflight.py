#!/usr/bin/env python3
"""An independent re-flight of NASA's two-stage rocket to orbit (NESC Atmos_17) in its plane
(the equator: x, y and pitch), written apart from rocketsim to check tests/validation.rs's
flights and to name the causes of their differences from NASA's SIM 06.

It takes NASA's numbers from data/nesc/atmos_17/tables.py (the DAVE-ML variables) and flies
them with RK4 at 5 ms, the steps split at the events: a point obeying F/m (the structure's
reference point of rocketsim's convention, SIM 06's integrated point), J2 gravity over the
rotating WGS-84 equator, the US 1976 atmosphere below 86 km (layer formulas) and isothermal
above, still air; thrust along body x through the centre of mass; lift CL(alpha), drag
CD(|alpha|) in wind axes, Cm(alpha) about the moment reference centre carried to the centre
of mass; mass, centre of mass and Iyy linear in the fuel fraction; stage 1 to depletion, 96.79 s
of coast, staging and stage 2 to depletion. The mass-rate moment is K * dIyy/dt * q with a
choice of K (1: rocketsim's -Idot*omega; 0.5 on the Earth-relative rate, kept after stage-2
burn-out: what SIM 06's moment column shows).

    python3 scripts/atmos17_reflight.py > data/nesc/atmos_17_reflight.csv

Standard library only. Variants (the `variant` column):
  declared   the vehicle file: S = 7 m^2, 0.1 ft/s along body x, rocketsim's -Idot*omega
  sim06_inputs   SIM 06's reference area (pi*1.5^2 m^2) and start (0.1 m/s straight up)
  sim06_moment   those and SIM 06's 0.5*|dIyy/dt|*q_E moment
"""
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "nesc", "atmos_17"))
import tables as nasa  # noqa: E402

FT = 0.3048
GM, AE, J2, WE = 3.986004418e14, 6378137.0, 1.08262668e-3, 7.292115e-5

# US 1976, 0-86 km: geopotential layers, then isothermal at the 86 km temperature.
_R, _M0, _G0, _R0 = 8.31432, 0.0289644, 9.80665, 6356766.0
_HB = [0.0, 11000.0, 20000.0, 32000.0, 47000.0, 51000.0, 71000.0, 84852.0]
_L = [-0.0065, 0.0, 0.001, 0.0028, 0.0, -0.0028, -0.002]
_TB, _PB = [288.15], [101325.0]
for _i in range(7):
    _t1 = _TB[-1] + _L[_i] * (_HB[_i + 1] - _HB[_i])
    _PB.append(_PB[-1] * (math.exp(-_G0 * _M0 * (_HB[_i + 1] - _HB[_i]) / (_R * _TB[-1])) if _L[_i] == 0
                          else (_TB[-1] / _t1) ** (_G0 * _M0 / (_R * _L[_i]))))
    _TB.append(_t1)


def density(z):
    h = _R0 * z / (_R0 + z)
    if h >= _HB[7]:
        t, p = _TB[7], _PB[7] * math.exp(-_G0 * _M0 * (h - _HB[7]) / (_R * _TB[7]))
    else:
        i = max(k for k in range(7) if _HB[k] <= h) if h > 0 else 0
        t = _TB[i] + _L[i] * (h - _HB[i])
        p = (_PB[i] * math.exp(-_G0 * _M0 * (h - _HB[i]) / (_R * _TB[i])) if _L[i] == 0
             else _PB[i] * (_TB[i] / t) ** (_G0 * _M0 / (_R * _L[i])))
    return p * _M0 / (_R * t)


class Stage:
    def __init__(self, ignite, burnout, fuel, thrust, isp, mrc):
        self.ignite, self.burnout, self.fuel = ignite, burnout, fuel
        self.thrust, self.flow = thrust, thrust / (isp * nasa.NASA_G0)
        self.burn_s = fuel / self.flow
        self.iyy_dot = (ignite["iyy"] - burnout["iyy"]) / self.burn_s
        self.mrc = mrc

    def props(self, used):
        p = nasa.linear(self.ignite, self.burnout, min(used, self.fuel), self.fuel)
        return p["m"], p["x"], p["iyy"]


STAGES = [Stage(nasa.STG1_IGNITE, nasa.STG1_BURNOUT, nasa.STG1_MAX_FUEL, nasa.STG1_THRUST,
                nasa.STG1_ISP, 16.91879),   # fullVehXref
          Stage(nasa.STG2_IGNITE, nasa.STG2_BURNOUT, nasa.STG2_MAX_FUEL, nasa.STG2_THRUST,
                nasa.STG2_ISP, 4.79798)]    # stg2Xref
COAST_S = 96.79


def fly(area, start, k, earth_rate, after_burnout, times, dt=0.005):
    def deriv(t, y, stage, firing, moment_on):
        x, yy, vx, vy, phi, wz, used = y
        st = STAGES[stage]
        m, xcg, iyy = st.props(used)
        r = math.hypot(x, yy)
        gf = -GM / r ** 3 * (1 + 1.5 * J2 * (AE / r) ** 2)
        xb, zb = (math.cos(phi), math.sin(phi)), (-math.sin(phi), math.cos(phi))
        vax, vay = vx + WE * yy, vy - WE * x
        u, w = vax * xb[0] + vay * xb[1], vax * zb[0] + vay * zb[1]
        v2 = u * u + w * w
        qbar = 0.5 * density(r - AE) * v2
        alpha = math.degrees(math.atan2(w, u)) if v2 > 0 else 0.0
        cl = nasa.lerp(alpha, nasa.ALPHA1, nasa.CL_TABLE)
        cd = nasa.lerp(abs(alpha), nasa.ALPHA1, nasa.CD_TABLE)
        cm = nasa.lerp(alpha, nasa.ALPHA2, nasa.CM_TABLE)
        ca, sa = math.cos(math.radians(alpha)), math.sin(math.radians(alpha))
        fx, fz = qbar * area * (-cd * ca + cl * sa), qbar * area * (-cd * sa - cl * ca)
        flow = 0.0
        if firing:
            fx += st.thrust
            flow = st.flow
        ax = gf * x + (fx * xb[0] + fz * zb[0]) / m
        ay = gf * yy + (fx * xb[1] + fz * zb[1]) / m
        moment = qbar * area * 3.0 * cm + (st.mrc - xcg) * fz   # cbar = 3 m; DXCG * Z
        q = -wz                                                  # NASA's pitch rate
        if moment_on:
            moment += k * st.iyy_dot * (q + WE if earth_rate else q)
        return [vx, vy, ax, ay, wz, -moment / iyy, flow]

    def rk4(t, y, h, ph):
        k1 = deriv(t, y, *ph)
        k2 = deriv(t + h / 2, [a + h / 2 * b for a, b in zip(y, k1)], *ph)
        k3 = deriv(t + h / 2, [a + h / 2 * b for a, b in zip(y, k2)], *ph)
        k4 = deriv(t + h, [a + h * b for a, b in zip(y, k3)], *ph)
        return [a + h / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(y, k1, k2, k3, k4)]

    pitch = math.radians(55.22)
    phi = math.pi / 2 - pitch
    if start == "readme":        # README.html: 0.1 ft/s along body x
        up, east = 0.1 * FT * math.sin(pitch), 0.1 * FT * math.cos(pitch)
    else:                        # SIM 06 at t = 0: 0.1 m/s straight up
        up, east = 0.1, 0.0
    y = [AE, 0.0, up, WE * AE + east, phi, WE, 0.0]
    burnout1 = STAGES[0].burn_s
    ignition = burnout1 + COAST_S
    burnout2 = ignition + STAGES[1].burn_s
    events = {burnout1: "burnout1", ignition: "ignition", burnout2: "burnout2"}
    phase = (0, True, True)
    t, out = 0.0, {}
    for stop in sorted(set(events) | set(times)):
        while t < stop - 1e-12:
            h = min(dt, stop - t)
            y = rk4(t, y, h, phase)
            t = stop if abs(t + h - stop) < 1e-12 else t + h
        event = events.get(stop)
        if event == "burnout1":
            phase, y[6] = (0, False, False), STAGES[0].fuel
        elif event == "ignition":
            phase, y[6] = (1, True, True), 0.0
        elif event == "burnout2":
            phase, y[6] = (1, False, after_burnout), STAGES[1].fuel
        if stop in times:
            out[stop] = list(y)
    return out


def state(y):
    x, yy, vx, vy, phi, wz, _ = y
    r, lon = math.hypot(x, yy), math.atan2(yy, x)
    east = -vx * math.sin(lon) + vy * math.cos(lon) - WE * r
    up = vx * math.cos(lon) + vy * math.sin(lon)
    return r - AE, east, -up, math.degrees(lon + math.pi / 2 - phi), math.degrees(-wz)


def main():
    times = [float(t) for t in range(10, 201, 10)]
    sim06_area = math.pi * 1.5 ** 2
    variants = [
        ("declared", 7.0, "readme", 1.0, False, False),
        ("sim06_inputs", sim06_area, "sim06", 1.0, False, False),
        ("sim06_moment", sim06_area, "sim06", 0.5, True, True),
    ]
    print("# scripts/atmos17_reflight.py: the planar re-flight of Atmos_17 (see its docstring); "
          "altitude of the integrated point above the equator, Earth-relative east and down "
          "velocity, pitch from the local horizontal, pitch rate relative to inertial space (NASA's q)")
    print("variant,time_s,altitude_m,v_east_m_s,v_down_m_s,pitch_deg,q_deg_s")
    for name, area, start, k, earth_rate, after in variants:
        res = fly(area, start, k, earth_rate, after, times)
        for t in times:
            alt, east, down, pitch, q = state(res[t])
            print(f"{name},{t:g},{alt:.3f},{east:.4f},{down:.4f},{pitch:.5f},{q:.6f}")


if __name__ == "__main__":
    main()
