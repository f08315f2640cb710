#!/usr/bin/env python3
"""Flies `rocketsim fmu`'s FMU in OpenModelica's OMSimulator and checks it against
`rocketsim run --json` (run by scripts/fmu-omsimulator; not part of the test command).

Usage: fmu_omsimulator.py FMU REFERENCE_JSON

A second importer besides our own tests: OMSimulator parses modelDescription.xml with its
own code (fmi4c) and drives the FMI 2.0 C API its own way, so anything it logs as a warning
or an error is worth a look. Exits non-zero on a logged warning or error, a failed call, an
event flagged outside its step, or a point off the reference by more than 1e-9 relative
(1e-6 absolute).
"""
import ctypes
import json
import os
import sys
import tempfile
import zipfile

try:
    from OMSimulator import Capi as oms  # OMSimulator 3.x
except ImportError:
    from OMSimulator import OMSimulator  # 2.x: the same C API calls, as methods
    oms = OMSimulator()

START, STOP, STEP = -1.0, 121.0, 0.1  # the FMU's own start (ignition); 0.1 s is 10 physics steps
CHECKS = ("x_m", "y_m", "alt_m", "mass_kg")

fmu_path, reference_path = sys.argv[1:3]
failures = []

# Collect OMSimulator's own warnings and errors (they are printed too) so that they fail the run.
logged = []
@ctypes.CFUNCTYPE(None, ctypes.c_int, ctypes.c_char_p)
def on_message(kind, message):  # oms_message_type_enu_t: info, warning, error, debug, trace
    if kind in (1, 2):
        logged.append(("warning", "error")[kind - 1] + ": " + message.decode(errors="replace"))
oms.obj.oms_setLoggingCallback(on_message)


def call(name, *args):
    """One OMSimulator call; a status other than ok is a failure (2.x returns ints)."""
    result = getattr(oms, name)(*args)
    value, status = result if isinstance(result, (list, tuple)) else (None, result)
    if getattr(status, "value", status) != 0:
        failures.append(f"{name}{args} returned {status}")
    return value


# OMSimulator no longer validates FMI 2.0 files itself, but its package ships the schema.
xsd = os.path.join(os.path.dirname(sys.modules[type(oms).__module__].__file__),
                   "schema", "fmi2", "fmi2ModelDescription.xsd")
if os.path.exists(xsd):
    from lxml import etree
    schema = etree.XMLSchema(etree.parse(xsd))
    with zipfile.ZipFile(fmu_path) as z:
        valid = schema.validate(etree.fromstring(z.read("modelDescription.xml")))
    print("modelDescription.xml against", xsd + ":", "valid" if valid else "INVALID")
    failures += [f"schema: {e}" for e in schema.error_log]

with open(reference_path) as f:
    reference = json.load(f)
points = {round(p["time_s"], 6): p for p in reference["points"] if p["body"] == "vehicle"}
events = {"event_" + e["name"]: e["time_s"] for e in reference["events"]}

def oms_time():
    """OMSimulator's own clock (oms_getTime; not in its Python wrapper)."""
    t = ctypes.c_double()
    oms.obj.oms_getTime(b"model", ctypes.byref(t))
    return t.value


with tempfile.TemporaryDirectory() as tmp:
    call("setTempDirectory", tmp)
    call("newModel", "model")
    call("addSystem", "model.root", 1)  # 1 = oms_system_wc: co-simulation, fixed communication step
    call("addSubModel", "model.root.rocket", fmu_path)
    call("setStartTime", "model", START)
    call("setStopTime", "model", STOP)
    call("setFixedStepSize", "model.root", STEP)
    call("setResultFile", "model", "")  # the values are read through the API instead
    call("instantiate", "model")
    call("initialize", "model")
    got, first_true = {}, {}
    for k in range(round((STOP - START) / STEP) + 1):
        t = round(START + k * STEP, 6)
        # OMSimulator adds up its step, so its clock drifts by ~1e-12 s, and stepUntil(t) from
        # just short of t would take one step more, past t. Aimed half a step short, stepUntil
        # takes exactly one whole step (the FMU snaps each point to its 0.01 s grid, to 1 ns).
        if k:
            call("stepUntil", "model", t - STEP / 2)
        if abs(oms_time() - t) > 1e-9:
            failures.append(f"OMSimulator's clock reads {oms_time()!r} s at the point {t} s")
        for name in events:  # when each event flag first reads true
            if name not in first_true and call("getBoolean", f"model.root.rocket.{name}"):
                first_true[name] = t
        if t in points:
            got[t] = {v: call("getReal", f"model.root.rocket.{v}") for v in CHECKS}
    call("terminate", "model")
    call("delete", "model")


def expected(point, name):
    return {"x_m": point["position_m"][0], "y_m": point["position_m"][1],
            "alt_m": point["geodetic"]["alt_m"], "mass_kg": point["mass_kg"]}[name]


print(f"\n{'t_s':>6} {'output':<8} {'OMSimulator':>22} {'rocketsim run':>22} {'|diff|':>10}")
for t, point in sorted(points.items()):
    for name in CHECKS:
        a, b = got.get(t, {}).get(name), expected(point, name)
        diff = abs(a - b) if a is not None else float("inf")
        bad = not diff <= max(1e-6, 1e-9 * abs(b))
        print(f"{t:6.1f} {name:<8} {a if a is not None else float('nan'):22.12f} {b:22.12f} "
              f"{diff:10.3g}{'  MISMATCH' if bad else ''}")
        if bad:
            failures.append(f"{name} at {t} s: {a} vs {b}")

print(f"\n{'event':<28} {'rocketsim run':>14} {'flag first true':>16}")
for name, t_ref in events.items():
    t = first_true.get(name)
    # A flag read at a communication point t covers the step (t - STEP, t].
    bad = t is None or not (t - STEP - 1e-9 < t_ref <= t + 1e-9)
    print(f"{name:<28} {t_ref:14.6f} {t if t is not None else float('nan'):16.2f}"
          f"{'  OUTSIDE ITS STEP' if bad else ''}")
    if bad:
        failures.append(f"{name}: fired at {t_ref} s, flag first true at {t}")

failures += [f"OMSimulator logged {m}" for m in logged]
print(f"\n{oms.getVersion()}: {len(logged)} warning(s)/error(s) logged")
for f in failures:
    print("FAIL:", f)
print("FAIL" if failures else "PASS: OMSimulator flies the FMU as `rocketsim run` does")
sys.exit(1 if failures else 0)
