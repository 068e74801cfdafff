#!/usr/bin/env python3
"""Plot one pipelay stage's results: the configuration and range graphs along the pipe.

Usage: python3 tools/plot_stage.py STAGE_DIR [-o out.png]

Reads STAGE_DIR/nodes.csv and STAGE_DIR/elements.csv (written by pipelay's result writer) and draws
one PNG (default STAGE_DIR/<stage folder>.png):
  - the configuration in elevation (x-z) and, when y varies, in plan (x-y), deformed (solid) over
    the reference (dashed, x - u);
  - one range graph per elements.csv result column against arc length, one curve per line.
Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib).
"""
import argparse
import csv
import math
import os
import sys

from plotting import pyplot

plt = pyplot("numpy")
import numpy as np  # noqa: E402  (after pyplot: it re-runs the script where numpy is)

# Columns of elements.csv that describe the element rather than a result.
ELEMENT_KEYS = {"element", "line", "node1", "node2", "arc_length_mid_m"}
UNITS = ("N", "Nm", "Nm^2", "m", "rad", "Pa", "1/m", "m/s", "kg/m", "N/m", "s")


def read_table(path):
    """A CSV file as {column: float array}, in header order."""
    with open(path, newline="") as stream:
        reader = csv.reader(stream)
        try:
            header = next(reader)
        except StopIteration:
            sys.exit(f"plot_stage: {path} is empty")
        rows = [row for row in reader if row]
    table = {}
    for i, name in enumerate(header):
        table[name] = np.array([float(row[i]) if row[i] != "" else math.nan for row in rows])
    return table


def label(column):
    """'wall_tension_N' -> 'wall tension [N]'; a column without a known unit keeps its name."""
    for unit in sorted(UNITS, key=len, reverse=True):
        if column.endswith("_" + unit):
            return column[: -len(unit) - 1].replace("_", " ") + f" [{unit.replace('Nm', 'N m')}]"
    return column.replace("_", " ")


def per_line(table, key="line"):
    """Row indices of each line, in line order."""
    lines = table[key]
    return [(int(l), np.nonzero(lines == l)[0]) for l in np.unique(lines)]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("stage_dir", help="a stage folder, OUTDIR/NN_<stage>")
    parser.add_argument("-o", "--output", help="PNG to write (default: STAGE_DIR/<folder>.png)")
    args = parser.parse_args()

    stage = os.path.normpath(args.stage_dir)
    name = os.path.basename(stage)
    for f in ("nodes.csv", "elements.csv"):
        if not os.path.isfile(os.path.join(stage, f)):
            sys.exit(f"plot_stage: {os.path.join(stage, f)} not found (was the stage run with csv output?)")
    nodes = read_table(os.path.join(stage, "nodes.csv"))
    elements = read_table(os.path.join(stage, "elements.csv"))
    output = args.output or os.path.join(stage, name + ".png")

    x, y, z = nodes["x_m"], nodes["y_m"], nodes["z_m"]
    x0, y0, z0 = x - nodes["ux_m"], y - nodes["uy_m"], z - nodes["uz_m"]
    scale = max(np.ptp(np.concatenate([x, z])) if x.size else 0.0, 1.0)
    show_plan = x.size > 0 and (np.ptp(np.concatenate([y, y0])) > 1e-9 * scale)

    columns = [c for c in elements if c not in ELEMENT_KEYS]
    top = 2 if show_plan else 1
    ncols = 2
    nrows_range = math.ceil(len(columns) / ncols)
    nrows = 1 + nrows_range
    fig = plt.figure(figsize=(12, 3.6 * nrows), constrained_layout=True)
    grid = fig.add_gridspec(nrows, ncols)
    fig.suptitle(f"pipelay stage {name}")

    node_lines = per_line(nodes)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]

    def color(line):
        return colors[line % len(colors)]

    views = [("x_m", "z_m", x, z, x0, z0, "elevation (x-z)")]
    if show_plan:
        views.append(("x_m", "y_m", x, y, x0, y0, "plan (x-y)"))
    for v, (hx, hy, a, b, a0, b0, title) in enumerate(views):
        ax = fig.add_subplot(grid[0, v] if top == 2 else grid[0, :])
        for line, rows in node_lines:
            ax.plot(a0[rows], b0[rows], "--", color="0.6", lw=1)
            ax.plot(a[rows], b[rows], "-", color=color(line), lw=1.5, label=f"line {line}")
        ax.set_xlabel(label(hx))
        ax.set_ylabel(label(hy))
        ax.set_title(title + ": deformed (solid), reference (dashed)")
        ax.grid(True, alpha=0.3)
        if len(node_lines) > 1:
            ax.legend(fontsize="small")

    s = elements["arc_length_mid_m"]
    element_lines = per_line(elements)
    for i, column in enumerate(columns):
        ax = fig.add_subplot(grid[1 + i // ncols, i % ncols])
        for line, rows in element_lines:
            ax.plot(s[rows], elements[column][rows], ".-", color=color(line), lw=1.2, ms=3,
                    label=f"line {line}")
        ax.set_xlabel("arc length [m]")
        ax.set_ylabel(label(column))
        ax.set_title(label(column).split(" [")[0])
        ax.grid(True, alpha=0.3)
        if len(element_lines) > 1:
            ax.legend(fontsize="small")

    fig.savefig(output, dpi=110)
    print(output)


if __name__ == "__main__":
    main()
