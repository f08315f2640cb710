"""What a flight software outside the simulator costs per computer cycle: in Python (the
`rocketsim` module), and over a socket on loopback (`rocketsim fsw --listen`), each measured
side by side with the built-in in process, in the same rounds, median of N.

    .venv/bin/python scripts/bench_flight_software.py [N] [BINARY]

N rounds (default 7); BINARY the release `rocketsim` (default target/release/rocketsim). The
paper vehicle's rigid-body flight, 6052 computer cycles of 20 ms. Not part of the test command.

- Python, forwarding: an object whose cycle() calls BuiltinFlightSoftware.cycle (the dicts
  cross twice: in to Python and on into the built-in, and back).
- Python, replaying: an object that returns the built-in's recorded replies, cycle by cycle
  (the same flight; its own code is a list lookup): the Python path alone, beyond the
  built-in's own work, is (replay - in process) / cycles + the built-in's own cycle.
- Socket: `rocketsim run --flight-software tcp://...` against `rocketsim fsw --listen`, whole
  processes, against `rocketsim run` in process.
"""

import pathlib
import statistics
import subprocess
import sys
import time

import rocketsim

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main(argv):
    n = int(argv[1]) if len(argv) > 1 else 7
    binary = argv[2] if len(argv) > 2 else str(ROOT / "target/release/rocketsim")
    v = rocketsim.Vehicle.default()

    class Forward:
        def __init__(self):
            self.b = rocketsim.BuiltinFlightSoftware(v)
            self.replies = []

        def start(self, t, a):
            return self.b.start(t, a)

        def cycle(self, t, rx):
            out = self.b.cycle(t, rx)
            self.replies.append(out)
            return out

    record = Forward()
    rocketsim.simulate(v, flight_software=record)
    first = rocketsim.BuiltinFlightSoftware(v)

    class Replay:
        def __init__(self):
            self.k = -1

        def start(self, t, a):
            return first.start(t, a)

        def cycle(self, t, rx):
            self.k += 1
            return record.replies[self.k]

    cycles = len(record.replies)
    rows = {"in process": [], "python, forwarding": [], "python, replaying": [],
            "process, in process": [], "process, socket": []}
    for _ in range(n):
        for name, make in (("in process", lambda: None), ("python, forwarding", Forward),
                           ("python, replaying", Replay)):
            sw = make()
            t0 = time.perf_counter()
            f = rocketsim.simulate(v, flight_software=sw)
            rows[name].append(time.perf_counter() - t0)
            assert f.outcome == "completed", f.outcome
        t0 = time.perf_counter()
        subprocess.run([binary, "run", "--fidelity", "rigid-body", "--json"], check=True,
                       stdout=subprocess.DEVNULL)
        rows["process, in process"].append(time.perf_counter() - t0)
        server = subprocess.Popen([binary, "fsw", "--listen", "0", "--once"], stdout=subprocess.PIPE,
                                  stderr=subprocess.DEVNULL, text=True)
        addr = server.stdout.readline().split()[-1]
        t0 = time.perf_counter()
        subprocess.run([binary, "run", "--fidelity", "rigid-body", "--json", "--flight-software",
                        f"tcp://{addr}"], check=True, stdout=subprocess.DEVNULL)
        rows["process, socket"].append(time.perf_counter() - t0)
        server.wait()
    med = {k: statistics.median(x) for k, x in rows.items()}
    print(f"{cycles} cycles, median of {n} rounds")
    for k, x in med.items():
        print(f"  {k:22s} {x * 1e3:8.1f} ms")
    per = lambda a, b: (med[a] - med[b]) / cycles * 1e6
    print(f"python path, forwarding:  {per('python, forwarding', 'in process'):6.1f} us a cycle more")
    print(f"python path, replaying:   {per('python, replaying', 'in process'):6.1f} us a cycle more")
    print(f"socket on loopback:       {per('process, socket', 'process, in process'):6.1f} us a cycle more")


if __name__ == "__main__":
    main(sys.argv)
