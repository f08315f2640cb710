"""Side-by-side speed of rocketsim and JSBSim on this machine (issue [J]).

Run by `scripts/bench-vs-jsbsim`, which sets up its environment. JSBSim's J246 launcher (one
rigid body at 120 Hz, its script J2461.xml, from the jsbsim wheel) runs in-process, its model
load excluded; rocketsim runs as the whole CLI process, start-up included: the comparison is
deliberately hard on rocketsim. Each figure is the median of --repeat runs, interleaved so
that a slow spell of the machine falls on every figure alike.

With --floor (issue [R]), rapier alone on the paper's stack (`examples/rapier_floor.rs`: the
same bodies, joints and integration parameters, simple forces, no rocketsim) runs in the same
rounds, as a whole process too, to 121 s and to the multibody's last impact: the floor under
the multibody, whose own share is the multibody's time over the floor's, less one.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time


def jsbsim_once():
    import jsbsim

    # JSBSim prints its banner and the script's notices to stdout: silenced, so that neither
    # the terminal is timed nor the table below is buried.
    sys.stdout.flush()
    devnull = os.open(os.devnull, os.O_WRONLY)
    saved = os.dup(1)
    os.dup2(devnull, 1)
    try:
        root = jsbsim.get_default_root_dir()
        fdm = jsbsim.FGFDMExec(root)
        fdm.set_debug_level(0)
        fdm.load_script(os.path.join("scripts", "J2461.xml"))
        fdm.run_ic()
        t0 = time.perf_counter()
        while fdm.run():
            pass
        wall = time.perf_counter() - t0
    finally:
        os.dup2(saved, 1)
        os.close(devnull)
        os.close(saved)
    return wall, fdm.get_sim_time()


def process_once(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t0


# A start takes a few milliseconds, so one spawn a round measured mostly what ran just before
# it (the other build's two-core campaign): each round takes the median of this many.
STARTS_PER_ROUND = 20


def start_once(cmd):
    return statistics.median(process_once(cmd) for _ in range(STARTS_PER_ROUND))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rocketsim", required=True, help="path of the rocketsim executable")
    ap.add_argument("--baseline", help="another rocketsim executable (e.g. an earlier build), timed in the same rounds")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--mc-runs", type=int, default=100)
    ap.add_argument("--floor", help="the rapier_floor example's executable (rapier alone on the same stack)")
    args = ap.parse_args()

    until = 121.0  # s of flight from the run's start (−1 s): ignition to just past cut-off
    span = until + 1.0
    # The paper's multibody flight ends when its last spent body lands (542.42 s in this
    # build; the figure per simulated second takes the end the run reports).
    full_span = None
    fidelities = ("point-mass", "rigid-body", "multibody")
    builds = {"rocketsim": args.rocketsim}
    if args.baseline:
        builds["baseline"] = args.baseline
    times = {"jsbsim": []}
    for b in builds:
        for k in ["bare", "startup", *fidelities, "multibody-full", "mc"]:
            times[f"{b}:{k}"] = []
    if args.floor:
        times["floor"] = []
        times["floor-full"] = []
    jsb_sim_s = None
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            wall, jsb_sim_s = jsbsim_once()
            times["jsbsim"].append(wall / jsb_sim_s)
            # The builds take turns going first: the one right after JSBSim's run (or after
            # the other's two-core campaign) ran measurably slower in its short flights.
            order = list(builds.items())
            if i % 2:
                order.reverse()
            for b, exe in order:
                times[f"{b}:bare"].append(start_once([exe, "--version"]))
                times[f"{b}:startup"].append(start_once([exe, "run", "--until", "0.01", "--json"]))
                for f in fidelities:
                    cmd = [exe, "run", "--fidelity", f, "--until", str(until), "--json"]
                    times[f"{b}:{f}"].append(process_once(cmd) / span)
                full = os.path.join(tmp, f"{b}-full.json")
                t0 = time.perf_counter()
                with open(full, "w") as out:
                    subprocess.run([exe, "run", "--fidelity", "multibody", "--json"], check=True,
                                   stdout=out, stderr=subprocess.DEVNULL)
                wall = time.perf_counter() - t0
                with open(full) as f:
                    full_span = json.load(f)["end"]["time_s"] + 1.0
                times[f"{b}:multibody-full"].append(wall / full_span)
                out = os.path.join(tmp, f"{b}-mc{i}")
                mc = [exe, "mc", "--runs", str(args.mc_runs), "--jobs", "2",
                      "--fidelity", "rigid-body", "--out", out]
                times[f"{b}:mc"].append(process_once(mc))
            if args.floor:
                times["floor"].append(process_once([args.floor, str(span)]) / span)
                times["floor-full"].append(process_once([args.floor, str(full_span)]) / full_span)
            print(f"  round {i + 1}/{args.repeat} done", file=sys.stderr)

    med = {k: statistics.median(v) for k, v in times.items()}
    print(f"Median of {args.repeat} rounds:")
    table(med, builds, args, jsb_sim_s, full_span)
    # This machine's speed drifts by tens of per cent within a run (its neighbours): a
    # figure's fastest round is the least disturbed, and its ratios the most repeatable.
    print()
    print(f"Fastest of {args.repeat} rounds:")
    table({k: min(v) for k, v in times.items()}, builds, args, jsb_sim_s, full_span)
    print()
    print(f"(median of {args.repeat}; spread per figure, min–max: " + ", ".join(
        f"{k} {min(v) / med[k]:.2f}–{max(v) / med[k]:.2f}" for k, v in times.items()) + ")")


def table(med, builds, args, jsb_sim_s, full_span):
    """The table of the figures in `med` (one statistic of each figure's rounds)."""
    jsb = med["jsbsim"]
    print(f"JSBSim {__import__('jsbsim').__version__} J246 (J2461.xml, {jsb_sim_s:.0f} s, 120 Hz), "
          f"in-process: {jsb * 1e3:.3f} ms per simulated second")
    print()
    header = "| granularity |" + "".join(f" {b}, ms per simulated s | vs JSBSim |" for b in builds)
    print(header)
    print("|---|" + "---:|---:|" * len(builds))
    for f in ("point-mass", "rigid-body", "multibody"):
        row = f"| {f} |"
        for b in builds:
            m = med[f"{b}:{f}"]
            ratio = jsb / m
            row += f" {m * 1e3:.3f} | {ratio:.2f}× {'faster' if ratio >= 1 else 'as fast'} |"
        print(row)
    row = f"| multibody to the last impact ({full_span:.0f} s) |"
    for b in builds:
        m = med[f"{b}:multibody-full"]
        row += f" {m * 1e3:.3f} | {jsb / m:.2f}× |"
    print(row)
    if args.floor:
        for key, label, mb in (("floor", "to 121 s", "multibody"),
                               ("floor-full", "to the last impact", "multibody-full")):
            m = med[key]
            row = f"| rapier alone on the same stack, {label} (the floor) |"
            for b in builds:
                row += f" {m * 1e3:.3f} | {jsb / m:.2f}× |"
            print(row)
        for key, label, mb in (("floor", "to 121 s", "multibody"),
                               ("floor-full", "to the last impact", "multibody-full")):
            row = f"| rocketsim's own share of a multibody run {label}, of rapier's |"
            for b in builds:
                row += f" {med[f'{b}:{mb}'] / med[key] - 1.0:.0%} | |"
            print(row)
    row = f"| `mc --runs {args.mc_runs} --jobs 2 --fidelity rigid-body`, s |"
    for b in builds:
        row += f" {med[f'{b}:mc']:.2f} | |"
    print(row)
    row = f"| start-up (`run --until 0.01`, median of {STARTS_PER_ROUND} a round), ms |"
    for b in builds:
        row += f" {med[f'{b}:startup'] * 1e3:.1f} | |"
    print(row)
    row = "| the bare process (`--version`, likewise), ms |"
    for b in builds:
        row += f" {med[f'{b}:bare'] * 1e3:.1f} | |"
    print(row)



if __name__ == "__main__":
    main()
