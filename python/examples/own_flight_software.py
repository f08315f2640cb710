"""Your own flight software flying the paper vehicle, in place of the built-in one.

    python python/examples/own_flight_software.py

It sees only its messages: the IMUs' increments (the ICD's imu1/imu2_increments, m/s and
rad), the sequence's events, and its clock. It integrates the gyros into an attitude, flies
the mission's pitch programme with a PD law on the mission's gain schedule, allocates the
channels to the boosters' and stage 2's swing angles (the 458 frame, servo2_commands),
holds the coast with the RCS, and cuts stage 2 off once its accelerometers have gained
CUTOFF_DV, time-tagged inside the cycle. It prints its cut-off beside the built-in's.
"""

import pathlib

import numpy as np

import rocketsim

DATA = pathlib.Path(__file__).resolve().parents[2] / "data" / "paper"
PROGRAM = np.loadtxt(DATA / "pitch_program.csv", delimiter=",", skiprows=2)  # time_s, pitch_deg
GAINS = np.loadtxt(DATA / "control_gains.csv", delimiter=",", skiprows=3)  # time_s, a0, a1 x3
CUTOFF_DV = 2150.0  # m/s sensed by stage 2's accelerometers from its ignition on
# Each engine's share of the roll channel in (dy, dz): the vehicle's allocation matrices.
ROLL = {"booster_1": (1, 0), "booster_2": (0, 1), "booster_3": (-1, 0), "booster_4": (0, -1),
        "stage2_1": (0.7071, 0.7071), "stage2_2": (-0.7071, 0.7071),
        "stage2_3": (-0.7071, -0.7071), "stage2_4": (0.7071, -0.7071)}
LIMIT = {"booster": np.radians(5.0), "stage2": np.radians(4.0)}
# The RCS's PD gains and limits about body x, y, z (roll, yaw, pitch): N.m/rad, N.m.s/rad, N.m.
KP, KD, TMAX = np.array([1e6, 3e7, 3e7]), np.array([1e6, 2.4e7, 2.4e7]), np.array([5e4, 5e5, 5e5])


def qmul(a, b):
    (w1, x1, y1, z1), (w2, x2, y2, z2) = a, b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def rotate(q, v):  # body axes -> launch frame
    return qmul(qmul(q, np.r_[0.0, v]), q * [1, -1, -1, -1])[1:]


def pitch_at(t):
    return np.radians(np.interp(t, PROGRAM[:, 0], PROGRAM[:, 1]))


class OwnFlightSoftware:
    def start(self, t_s, alignment):
        self.q = np.array(alignment["imu_stage1"]["quaternion"])
        self.imu, self.phase, self.dv2, self.last = "imu1", "pad", 0.0, t_s

    def cycle(self, t_s, received):
        dt, self.last = t_s - self.last, t_s
        for event in received.get("sequence", {}):
            self.phase = {"liftoff": "stage1", "stage1_cutoff": "coast",
                          "stage2_tvc_authority": "stage2"}.get(event, self.phase)
            self.imu = "imu2" if event == "stage1_separation" else self.imu
        inc = received.get(f"{self.imu}_increments")
        if inc is None or self.phase == "pad":
            return self.commands(np.zeros(3), np.zeros(3), np.zeros(3))
        dth = np.array([inc["dtheta_x"], inc["dtheta_y"], inc["dtheta_z"]])
        dv = np.linalg.norm([inc["dv_x"], inc["dv_y"], inc["dv_z"]])
        angle = np.linalg.norm(dth)  # the attitude turns by exp(dtheta)
        self.q = qmul(self.q, np.r_[np.cos(angle / 2), np.sinc(angle / 2 / np.pi) / 2 * dth])
        x, y, z = (rotate(self.q, axis) for axis in np.eye(3))  # body axes in the launch frame
        pitch, yaw, roll = np.arctan2(x[1], x[0]), -np.arcsin(x[2]), np.arctan2(y[2], z[2])
        err = np.array([pitch - pitch_at(t_s), yaw, roll])
        # Pitch rate about body z, yaw about y, roll about x, less the programme's.
        rate = dth[[2, 1, 0]] / dt - [(pitch_at(t_s + 0.01) - pitch_at(t_s)) / 0.01, 0, 0]
        g = [np.interp(t_s, GAINS[:, 0], GAINS[:, k]) for k in range(1, 7)]
        u = np.array(g[0::2]) * err + np.array(g[1::2]) * rate
        out = self.commands(u if self.phase != "coast" else np.zeros(3), err, rate)
        if self.phase == "stage2":
            self.dv2 += dv
            if self.dv2 + dv >= CUTOFF_DV:  # reached within the next cycle: time-tag it
                t_cut = t_s + (CUTOFF_DV - self.dv2) / dv * dt
                out["sequence_command"] = {"stage2_cutoff": t_cut}
        return out

    def commands(self, u, err, rate):
        def angles(engines):
            return {f"{e}_{axis}": float(np.clip(u[1 - i] + ROLL[e][i] * u[2],
                                                 -LIMIT[e.split("_")[0]], LIMIT[e.split("_")[0]]))
                    for e in engines for i, axis in enumerate(("dy", "dz"))}
        torque = np.zeros(3)
        if self.phase == "coast":
            torque = np.clip(-KP * err[::-1] - KD * rate[::-1], -TMAX, TMAX)
        return {"booster_commands": {"height": 0.0, **angles(f"booster_{k}" for k in range(1, 5))},
                "servo2_commands": angles(f"stage2_{k}" for k in range(1, 5)),
                "rcs_command": dict(zip(("x_n_m", "y_n_m", "z_n_m"), map(float, torque)))}


if __name__ == "__main__":
    for name, flight in (("built-in", rocketsim.simulate()),
                         ("own", rocketsim.simulate(flight_software=OwnFlightSoftware()))):
        c = flight.cutoff()
        assert c is not None, flight.outcome
        speed = np.linalg.norm([c["vx_m_s"], c["vy_m_s"], c["vz_m_s"]])
        print(f"{name:9s} {flight.outcome}: cut-off at {c['time_s']:.3f} s, altitude "
              f"{c['alt_m']:.0f} m, inertial speed {speed:.1f} m/s, "
              f"flight-path angle {c['flight_path_angle_deg']:.2f} deg")
