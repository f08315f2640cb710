"""The paper's figures and table: Figures 11–14 as PNG files, Table 2 as text.

::

    import rocketsim.plots
    paths = rocketsim.plots.paper_figures("figures", fidelities=("point-mass", "rigid-body"))
    print(rocketsim.plots.table2())

Needs matplotlib (``pip install matplotlib``, or the ``rocketsim[plots]`` extra); it is imported
only when a figure is drawn. The figures are drawn on matplotlib's Agg canvas without pyplot, so
drawing them neither opens a window nor changes the pyplot state of the caller.
"""

from __future__ import annotations

import math
import pathlib
from typing import Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._rocketsim import Flight, Vehicle

__all__ = ["paper_figures", "table2"]

PathLike = Union[str, "pathlib.Path"]

# One colour and dash per granularity, the same in every figure.
_STYLE = {
    "point-mass": dict(color="tab:blue", linestyle="-", linewidth=2.4, alpha=0.6),
    "rigid-body": dict(color="tab:red", linestyle="--", linewidth=1.4),
    "multibody": dict(color="tab:green", linestyle=":", linewidth=1.8),
}


def _figure_class():
    try:
        from matplotlib.figure import Figure
    except ImportError as e:  # pragma: no cover - exercised by monkeypatching
        raise ImportError("rocketsim.plots needs matplotlib: pip install matplotlib") from e
    return Figure


def _marked_events(flight: Flight) -> List[Tuple[float, str]]:
    """Cut-offs, separations and ignitions worth a vertical line: (time s, label)."""
    keep = ("cutoff", "separation", "jettison", "ignition")
    out = []
    for t, name, _cause in flight.events:
        if any(k in name for k in keep) and t > 0.0:
            out.append((t, name.replace("_", " ")))
    return out


# Colours of the event lines (none of them a granularity's).
_EVENT_COLOURS = ["tab:purple", "tab:orange", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "black", "tab:gray"]


def _event_groups(events: Sequence[Tuple[float, str]]) -> List[Tuple[float, str]]:
    """Events that fire together (within 0.3 s) share one line and one label."""
    groups: List[Tuple[float, List[str]]] = []
    for t, name in sorted(events):
        if groups and t - groups[-1][0] < 0.3:
            groups[-1][1].append(name)
        else:
            groups.append((t, [name]))
    return [(t, " + ".join(names)) for t, names in groups]


def _mark_events(axes, events: Sequence[Tuple[float, str]]) -> list:
    """A vertical line at each event in every panel, numbered along the top of the first
    (numbers of close events staggered in height); returns legend handles and labels."""
    from matplotlib.lines import Line2D

    items = []
    for k, (t, name) in enumerate(_event_groups(events)):
        colour = _EVENT_COLOURS[k % len(_EVENT_COLOURS)]
        for ax in axes:
            ax.axvline(t, color=colour, linewidth=0.9, linestyle="-.", zorder=0)
        axes[0].annotate(
            str(k + 1),
            xy=(t, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(0, 3 + 9 * (k % 3)),
            textcoords="offset points",
            ha="center",
            va="bottom",
            fontsize=7,
            color=colour,
            annotation_clip=False,
        )
        items.append((Line2D([], [], color=colour, linewidth=0.9, linestyle="-."), f"{k + 1}  {name}, {t:.2f} s"))
    return items


def _legend(ax, flights: Sequence[Flight], items) -> None:
    handles, labels = ax.get_legend_handles_labels()
    for h, lab in items:
        handles.append(h)
        labels.append(lab)
    title = "granularity; events"
    if len(flights) > 1:
        title += f" of the {flights[0].fidelity} flight"
    ax.legend(handles, labels, loc="best", fontsize=7, title=title, title_fontsize=7, framealpha=0.9)


def _window(flights: Sequence[Flight]) -> Tuple[float, float]:
    """The powered phase: from the first sample to the latest last cut-off."""
    lo = min(float(f.time[0]) for f in flights)
    hi = max(_powered_end(f) for f in flights)
    return lo, hi


def _fly(vehicle: Optional[Vehicle], fidelities: Sequence[str]) -> List[Flight]:
    from . import simulate

    return [simulate(vehicle, fidelity=f) for f in fidelities]


def _powered_end(flight: Flight) -> float:
    c = flight.cutoff()
    return float(c["time_s"]) if c is not None else float(flight.time[-1])


def _plot_three(
    path: pathlib.Path,
    flights: Sequence[Flight],
    title: str,
    labels: Sequence[str],
    values,
) -> pathlib.Path:
    """Three stacked panels sharing the time axis, one line per flight in each."""
    Figure = _figure_class()
    fig = Figure(figsize=(8.0, 9.0), dpi=150, layout="constrained")
    axes = list(np.atleast_1d(fig.subplots(len(labels), 1, sharex=True)))
    lo, hi = _window(flights)
    for k, (ax, label) in enumerate(zip(axes, labels)):
        for f in flights:
            keep = f.time <= hi + 1e-9
            ax.plot(f.time[keep], values(f)[keep, k], label=f.fidelity, **_STYLE.get(f.fidelity, {}))
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    items = _mark_events(axes, [(t, n) for t, n in _marked_events(flights[0]) if t <= hi + 1e-9])
    axes[-1].set_xlabel("time from lift-off (s)")
    axes[-1].set_xlim(lo, hi + 0.01 * (hi - lo))
    _legend(axes[-1], flights, items)
    fig.suptitle(f"{title}\n{flights[0].vehicle}", fontsize=11)
    fig.savefig(path, format="png")
    return path


def paper_figures(
    out_dir: PathLike,
    fidelities: Iterable[str] = ("rigid-body",),
    vehicle: Optional[Vehicle] = None,
) -> List[pathlib.Path]:
    """Fly the vehicle (by default the paper's) at each granularity and write the paper's
    Figures 11–14 as PNG files into ``out_dir`` (created if missing).

    - ``fig11_position.png``: x, y, z in the launch frame vs time (km);
    - ``fig12_mass.png``: mass of the vehicle proper vs time (t);
    - ``fig13_velocity.png``: vx, vy, vz in the launch frame vs time (m/s);
    - ``fig14_attitude.png``: pitch, yaw, roll in the launch frame vs time (degrees).

    Every figure shows the powered phase, from the first sample (on the pad, before lift-off)
    to the latest last engine cut-off: the paper's flight ends there (the multibody run goes
    on while the spent bodies fall; that coast is left out). One line per granularity;
    numbered vertical lines mark the cut-offs, separations and ignitions of the first
    granularity's flight, listed in the legend. Returns the paths written, in figure order.
    """
    fids = [str(f) for f in fidelities]
    if not fids:
        raise ValueError("fidelities: give at least one granularity")
    _figure_class()  # fail before flying if matplotlib is missing
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    flights = _fly(vehicle, fids)
    paths = [
        _plot_three(
            out / "fig11_position.png",
            flights,
            "Fig. 11 — Position in the launch frame, powered phase",
            ["x, downrange (km)", "y, up (km)", "z (km)"],
            lambda f: f.position / 1e3,
        ),
        _plot_mass(out / "fig12_mass.png", flights),
        _plot_three(
            out / "fig13_velocity.png",
            flights,
            "Fig. 13 — Inertial velocity in the launch frame, powered phase",
            ["vx (m/s)", "vy (m/s)", "vz (m/s)"],
            lambda f: f.velocity,
        ),
        _plot_three(
            out / "fig14_attitude.png",
            flights,
            "Fig. 14 — Attitude in the launch frame, powered phase",
            ["pitch (deg)", "yaw (deg)", "roll (deg)"],
            lambda f: f.attitude,
        ),
    ]
    return paths


def _plot_mass(path: pathlib.Path, flights: Sequence[Flight]) -> pathlib.Path:
    Figure = _figure_class()
    fig = Figure(figsize=(8.0, 5.0), dpi=150, layout="constrained")
    ax = fig.subplots()
    lo, hi = _window(flights)
    for f in flights:
        keep = f.time <= hi + 1e-9
        ax.plot(f.time[keep], f.mass[keep] / 1e3, label=f.fidelity, **_STYLE.get(f.fidelity, {}))
    items = _mark_events([ax], [(t, n) for t, n in _marked_events(flights[0]) if t <= hi + 1e-9])
    ax.set_xlabel("time from lift-off (s)")
    ax.set_ylabel("mass (t)")
    ax.set_xlim(lo, hi + 0.01 * (hi - lo))
    ax.set_ylim(bottom=0.0)
    ax.grid(True, alpha=0.3)
    _legend(ax, flights, items)
    fig.suptitle(f"Fig. 12 — Mass of the vehicle\n{flights[0].vehicle}", fontsize=11)
    fig.savefig(path, format="png")
    return path


_LABELS = ["X/m", "Y/m", "Z/m", "Vx/(m/s)", "Vy/(m/s)", "Vz/(m/s)"]
_KEYS = ["x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s"]


def table2(flight: Optional[Flight] = None, vehicle: Optional[Vehicle] = None) -> str:
    """The paper's Table 2 as ``rocketsim run`` prints it: the state at each reference time
    beside the vehicle's reference column (``Vehicle.reference``, for the paper vehicle the
    "paper Std" rows of paper_table2.csv), their difference and the difference in percent.

    ``flight`` is by default the point-mass flight of ``vehicle`` (the ``rocketsim run``
    default); ``vehicle`` is by default the paper vehicle, and must be the one ``flight``
    flew. Returns the text (print it).
    """
    if vehicle is None:
        vehicle = Vehicle.default()
    if flight is None:
        from . import simulate

        flight = simulate(vehicle, fidelity="point-mass")
    if flight.vehicle != vehicle.name:
        raise ValueError(
            f"the flight is of vehicle {flight.vehicle!r}, the reference of {vehicle.name!r}: "
            "pass the vehicle it flew as vehicle="
        )
    ref = vehicle.reference
    if ref is None:
        raise ValueError(f"vehicle {vehicle.name!r} declares no [reference] trajectory")
    lines = [f"{flight.vehicle} — {flight.fidelity} flight, dt {flight.dt} s, seed {flight.seed}"]
    end = float(flight.time[-1])
    for p in ref["points"]:
        t = p["time_s"]
        lines.append("")
        try:
            s = flight.at(t)
        except ValueError:
            lines.append(f"{_num(t)} s: not reached (the run ended at {end:.3f} s)")
            continue
        lines.append(f"{'':>10}  {'rocketsim':>14} {ref['source']:>14} {'difference':>12} {'%':>9}   t = {_num(t)} s")
        for label, k in zip(_LABELS, _KEYS):
            sim, std = s[k], p[k]
            d = sim - std
            pct = 100.0 * d / std if std != 0 else math.nan
            lines.append(f"{label:>10}  {sim:>14.3f} {std:>14.3f} {d:>+12.3f} {pct:>+9.4f}")
    if ref.get("note"):
        lines.append("")
        lines.append(f"note: {ref['note']}")
    return "\n".join(lines) + "\n"


def _num(t: float) -> str:
    """A time as Rust's Display prints an f64 (30 for 30.0, 120.043 as is)."""
    return str(int(t)) if float(t).is_integer() else repr(float(t))
