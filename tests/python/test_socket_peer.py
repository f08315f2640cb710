"""A socket peer written here from the protocol's description (README, "Your own flight
software"), with Python's socket and struct: it listens, shakes hands on the interface's
FNV-1a hash, decodes the ICD's 16-bit words itself with the scaling the interface states (and
the vehicle file declares), hands the messages to the built-in flight software, encodes what it
sends back into words, and the paper flight through it is the in-process flight to the byte."""

import socket
import struct
import threading
import tomllib

import numpy as np
import pytest

import rocketsim

HELLO, WELCOME, START, CYCLE, REPLY, ERROR, END = range(1, 8)


def fnv1a(data: bytes) -> int:
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def parse_interface(text):
    """Ports by number: (name, direction, words or None, [field dicts])."""
    lines = text.splitlines()
    assert lines[0] == "rocketsim flight software interface 1"
    ports = []
    for line in lines[1:]:
        w = line.split()
        if w[0] == "port":
            words = int(w[5]) if w[4] == "words" else None
            ports.append({"name": w[2], "dir": w[3], "words": words, "fields": []})
        else:
            f = {"name": w[2], "unit": w[3]}
            if len(w) > 4:
                kv = dict(zip(w[4::2], w[5::2]))
                f.update(word=int(kv["word"]), shift=int(kv["shift"]), bits=int(kv["bits"]),
                         lsb=float(kv["lsb"]), signed=kv["signed"] == "true")
            ports[-1]["fields"].append(f)
    return ports


def decode(port, words):
    out = {}
    for f in port["fields"]:
        raw = (words[f["word"]] >> f["shift"]) & ((1 << f["bits"]) - 1)
        if f["signed"] and raw >> (f["bits"] - 1):
            raw -= 1 << f["bits"]
        out[f["name"]] = raw * f["lsb"]
    return out


def encode(port, values):
    words = [0] * port["words"]
    for f in port["fields"]:
        n = f["bits"]
        lo, hi = (-(1 << (n - 1)), (1 << (n - 1)) - 1) if f["signed"] else (0, (1 << n) - 1)
        x = values[f["name"]] / f["lsb"]
        count = int(np.floor(abs(x) + 0.5)) * (1 if x >= 0 else -1)  # half away from zero
        count = min(max(count, lo), hi)
        words[f["word"]] |= (count & ((1 << f["bits"]) - 1)) << f["shift"]
    return words


class Frames:
    def __init__(self, conn):
        self.conn = conn

    def read(self):
        n = struct.unpack(">I", self.exact(4))[0]
        body = self.exact(n)
        return body[0], body[1:]

    def exact(self, n):
        buf = b""
        while len(buf) < n:
            chunk = self.conn.recv(n - len(buf))
            if not chunk:
                raise EOFError
            buf += chunk
        return buf

    def write(self, kind, body):
        self.conn.sendall(struct.pack(">IB", len(body) + 1, kind) + body)


def peer(listener, vehicle, ports, imu_names, seen):
    conn, _ = listener.accept()
    f = Frames(conn)
    builtin = rocketsim.BuiltinFlightSoftware(vehicle)
    kind, body = f.read()
    assert kind == HELLO
    version, their_hash, n = struct.unpack(">HQH", body[:12])
    seen["hello"] = (version, their_hash, body[12:12 + n].decode())
    f.write(WELCOME, struct.pack(">HQ", 1, seen["hash"]))
    while True:
        kind, body = f.read()
        if kind == END:
            return
        at = 0
        def take(fmt):
            nonlocal at
            vals = struct.unpack_from(">" + fmt, body, at)
            at += struct.calcsize(">" + fmt)
            return vals
        if kind == START:
            (t,) = take("d")
            (n,) = take("H")
            alignment = {}
            for _ in range(n):
                (imu,) = take("H")
                v = take("10d")
                alignment[imu_names[imu]] = {"position_m": list(v[0:3]), "velocity_m_s": list(v[3:6]),
                                             "quaternion": list(v[6:10])}
            out = builtin.start(t, alignment)
        else:
            assert kind == CYCLE
            (t,) = take("d")
            (n,) = take("H")
            received = {}
            for _ in range(n):
                port, count = take("HH")
                p = ports[port]
                assert p["dir"] == "to"
                if p["words"] is not None:
                    received[p["name"]] = decode(p, take(f"{count}H"))
                else:
                    vals = take(f"{count}d")
                    received[p["name"]] = {fl["name"]: x for fl, x in zip(p["fields"], vals)
                                           if not (p["name"] == "sequence" and x != x)}
            seen["cycles"] = seen.get("cycles", 0) + 1
            out = builtin.cycle(t, received)
        reply = b""
        msgs = [(k, v) for k, v in out.items() if k != "telemetry"]
        reply += struct.pack(">H", len(msgs))
        for name, values in msgs:
            i = next(k for k, p in enumerate(ports) if p["name"] == name)
            p = ports[i]
            if p["words"] is not None:
                w = encode(p, values)
                reply += struct.pack(f">HH{len(w)}H", i, len(w), *w)
            else:
                xs = [values.get(fl["name"], float("nan")) for fl in p["fields"]]
                reply += struct.pack(f">HH{len(xs)}d", i, len(xs), *xs)
        tel = out["telemetry"]
        nav = tel.get("navigation")
        flags = (1 if nav else 0) | (2 if "stop" in tel else 0)
        reply += struct.pack(">B", flags)
        if nav:
            reply += struct.pack(">H10d", imu_names.index(nav["imu"]), *nav["position_m"],
                                 *nav["velocity_m_s"], *nav["quaternion"])
        reply += struct.pack(">4d", *tel["attitude_error_rad"], tel["lateral_yaw_rad"])
        notices = tel.get("events", [])
        reply += struct.pack(">H", len(notices))
        for pair in notices + ([tel["stop"]] if "stop" in tel else []):
            for s in pair:
                b = s.encode()
                reply += struct.pack(">H", len(b)) + b
        f.write(REPLY, reply)


@pytest.mark.parametrize("faults", [None, ["imu1:no-response@40"]])
def test_a_python_socket_peer_decoding_the_icd_itself_flies_the_in_process_flight(repo, faults):
    v = rocketsim.Vehicle.default()
    text = v.flight_software_interface()
    ports = parse_interface(text)
    # The scaling it decodes with is the vehicle file's ICD.
    icd = tomllib.loads((repo / "data/paper/vehicle.toml").read_text())["buses"]
    declared = {m["name"]: m for m in icd["main"]["messages"] + icd["link458"]["messages"]}
    for p in ports:
        if p["words"] is not None:
            for fl in p["fields"]:
                d = next(x for x in declared[p["name"]]["fields"] if x["name"] == fl["name"])
                assert (fl["lsb"], fl["signed"], fl["word"]) == (d["lsb"], d["signed"], d["word"])
    imu_names = ["imu_stage1", "imu_stage2"]
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)
    seen = {"hash": fnv1a(text.encode())}
    t = threading.Thread(target=peer, args=(listener, v, ports, imu_names, seen), daemon=True)
    t.start()
    remote = rocketsim.simulate(v, faults=faults, flight_software=f"tcp://127.0.0.1:{listener.getsockname()[1]}")
    t.join(timeout=10)
    local = rocketsim.simulate(v, faults=faults)
    assert seen["hello"] == (1, seen["hash"], v.name)
    assert seen["cycles"] > 6000
    assert remote.outcome == local.outcome and remote.events == local.events
    for name, x in local.columns.items():
        assert np.array_equal(x, remote.columns[name], equal_nan=True), name
    assert np.array_equal(local.bus_log["command_word"], remote.bus_log["command_word"])
    assert local.bus_log["data_words"] == remote.bus_log["data_words"]


def test_a_socket_address_that_does_not_parse_or_answer_is_refused():
    with pytest.raises(rocketsim.InputError, match="tcp://HOST:PORT"):
        rocketsim.simulate(flight_software="udp://127.0.0.1:1")
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    with pytest.raises(rocketsim.SimulationError, match="cannot connect"):
        rocketsim.simulate(flight_software=f"tcp://127.0.0.1:{port}")
