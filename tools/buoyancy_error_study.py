#!/usr/bin/env python3
"""The error study of de Vries et al. (2019), Figure 6: the Section 8.1 pipe with 10 equal and 10
unequal elements, with and without the buoyancy moments, against the 100-element solution.

    python3 tools/buoyancy_error_study.py [--pipelay build/pipelay] [-o out/buoyancy_error_study]

Writes error_along_pipe.csv (s, then e = |d - d_bench| / |d_bench| per variant, at the nodes the
variant shares with the benchmark) and error_along_pipe.png (log10 e against s, like Figure 6).
The unequal mesh grades from 7 m at the clamp, where the curvature is largest, to 14 m at the free
end (the paper does not give its lengths; these are whole metres so that every node is also a
benchmark node).
"""
import argparse
import csv
import math
import os
import subprocess
import tempfile

from plotting import pyplot

HERE = os.path.dirname(os.path.abspath(__file__))
TOP = os.path.dirname(HERE)
SCENE = os.path.join(TOP, "inputs", "paper", "buoyancy_8_1_free_end.yaml")
UNEQUAL = [7, 7, 8, 9, 9, 10, 11, 12, 13, 14]
VARIANTS = [  # label, mesh line, buoyancy moments
    ("10 equal, with moments", "elements: 10", True),
    ("10 equal, without moments", "elements: 10", False),
    ("10 unequal, with moments", "element_lengths: %s" % UNEQUAL, True),
    ("10 unequal, without moments", "element_lengths: %s" % UNEQUAL, False),
]


def run(pipelay, text, folder):
    """Runs a scene given as text; returns {arc length: displacement vector} of its last stage."""
    os.makedirs(folder, exist_ok=True)
    scene = os.path.join(folder, "scene.yaml")
    with open(scene, "w") as f:
        f.write(text)
    subprocess.run([pipelay, "--quiet", "--overwrite", scene, "-o", os.path.join(folder, "out")],
                   check=True, stdout=subprocess.DEVNULL)
    nodes = {}
    with open(os.path.join(folder, "out", "01_lift", "nodes.csv")) as f:
        for row in csv.DictReader(f):
            nodes[round(float(row["arc_length_m"]), 6)] = [float(row[k]) for k in ("ux_m", "uy_m", "uz_m")]
    return nodes


def variant(text, mesh, moments):
    text = text.replace("elements: 100", mesh)
    return text.replace("moments: true", "moments: %s" % ("true" if moments else "false"))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pipelay", default=os.path.join(TOP, "build", "pipelay"))
    parser.add_argument("-o", "--output", default=os.path.join(TOP, "out", "buoyancy_error_study"))
    args = parser.parse_args()
    with open(SCENE) as f:
        base = f.read()
    work = tempfile.mkdtemp(prefix="pipelay_fig6_")
    bench = run(args.pipelay, base, os.path.join(work, "benchmark"))
    errors = {}
    for i, (label, mesh, moments) in enumerate(VARIANTS):
        nodes = run(args.pipelay, variant(base, mesh, moments), os.path.join(work, "v%d" % i))
        errors[label] = {}
        for s, d in nodes.items():
            b = bench[s]
            norm = sum(x * x for x in b) ** 0.5
            if norm > 1e-9:  # the clamped node does not move: no relative error there
                errors[label][s] = sum((x - y) ** 2 for x, y in zip(d, b)) ** 0.5 / norm

    os.makedirs(args.output, exist_ok=True)
    stations = sorted(set(s for e in errors.values() for s in e))
    table = os.path.join(args.output, "error_along_pipe.csv")
    with open(table, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["s_m"] + [label for label, _, _ in VARIANTS])
        for s in stations:
            w.writerow([s] + [("%.6e" % errors[l][s]) if s in errors[l] else "" for l, _, _ in VARIANTS])
    for label, _, _ in VARIANTS:
        print("%s: error at the free end %.3e" % (label, errors[label][max(errors[label])]))

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for (label, _, _), style in zip(VARIANTS, ["o-", "s--", "^-", "v--"]):
        s = sorted(errors[label])
        ax.plot(s, [math.log10(errors[label][x]) for x in s], style, label=label)
    ax.set_xlabel("s [m]")
    ax.set_ylabel("log10 e,  e = |d - d_bench| / |d_bench|")
    ax.set_title("Error against the 100-element solution (paper's Figure 6)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(args.output, "error_along_pipe.png"), dpi=120)
    print("wrote %s and error_along_pipe.png" % table)


if __name__ == "__main__":
    main()
