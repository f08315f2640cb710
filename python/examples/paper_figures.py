"""Draw the paper's Figures 11–14 and print its Table 2.

    python python/examples/paper_figures.py [OUT_DIR] [FIDELITY ...]

Writes fig11_position.png … fig14_attitude.png into OUT_DIR (default: ./figures), one line per
granularity (default: point-mass and rigid-body), and prints Table 2: the point-mass flight at
30, 60, 90 and 120 s beside the paper's "Std" column. Needs `pip install matplotlib` (or the
rocketsim[plots] extra) besides rocketsim.
"""

import sys

import rocketsim
import rocketsim.plots


def main(argv):
    out_dir = argv[1] if len(argv) > 1 else "figures"
    fidelities = argv[2:] or ["point-mass", "rigid-body"]
    vehicle = rocketsim.Vehicle.default()
    for path in rocketsim.plots.paper_figures(out_dir, fidelities=fidelities, vehicle=vehicle):
        print(f"wrote {path}")
    print()
    print(rocketsim.plots.table2(vehicle=vehicle), end="")


if __name__ == "__main__":
    main(sys.argv)
