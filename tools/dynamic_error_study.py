#!/usr/bin/env python3
"""What accuracy costs in wall time in the paper's dynamic J-lay (inputs/paper/jlay_dynamic_8_5.yaml).

    python3 tools/dynamic_error_study.py [--pipelay build/pipelay] [--studies time_step tolerance newton mesh effects]
                                         [--duration 180] [--plot error_vs_time.png]

Each study runs variants of the scene (text substitutions on its YAML), each as
`pipelay SCENE --quiet -o DIR`, and compares the lay stage's history (04_lay/history.csv) with a
reference run of the same study:
  - time_step: 0.4, 0.2, 0.1 (the scene's), 0.05, 0.025 s; reference 0.0125 s. Compared at the
    times the series share, every 0.4 s. (This study found the seabed nodes bouncing at 0.05 and
    0.025 s, between the 0.02 s period of the per-node penalty contact and 0.1 s, while the contact
    force was HHT-averaged; it now acts at each step's end, see README "Contact in time steps".)
  - tolerance: the Newton tolerances (solver: relative_update_tolerance, residual_tolerance; the
    scene's, else pipelay's defaults 1e-8 and 1e-6) 100 and 10 times looser, as they are, 100
    times tighter; reference the tightest.
  - newton: full and modified Newton (solver: newton) at the scene's tolerances; reference full
    Newton with both tolerances 100 times tighter.
  - mesh: 10, 20 (the scene's), 40, 80 elements; reference 160. The seabed's penalty is per node,
    so it is scaled by 20 / elements (the same seabed per metre: tools/jlay_mesh.py), and the
    history's nodes become the one node that every mesh has at 100 m from the start
    (pipe.node<elements/2>, the paper's node C).
  - effects: the scene as it is (the reference), then one effect changed at a time: the waves'
    kinematics exact (at every Newton iterate, instead of once per step to first order), buoyancy
    without the moments, buoyancy without the area-mismatch force, no added mass.
Per variant it reports the largest difference from the reference over the record, in kN and as a
share of the reference's range (max - min over the record), of the top tension and of the
touchdown x, and the top tension's root-mean-square difference after the sea's ramp-in (rms*:
the largest difference may be one event; the time step's is in the first 20 s, where the start
of the lay rings at 3.7 Hz, +-7 kN at 0.0125 s, which steps of 0.025 s and longer damp away.
After the ramp the rms difference stays at 0.26-0.27 kN from 0.1 down to 0.025 s, 0.4 kN at
0.4 s: what the reference's step keeps of that ringing, HHT's alpha = -0.3 damps at the others);
the same rms difference in the waves' band ("band": both top tensions averaged over 1.2 s about
each compared time, which keeps the waves' 5-20 s periods and takes that ringing down to 7 %):
for the time step it falls as dt^2 (0.22, 0.088, 0.024 kN at 0.4, 0.2, 0.1 s) to the
reference's own 0.016-0.019 kN at 0.05 and 0.025 s; the largest distance between the
displacements of the node at 100 m (node C); the
run's wall time (the whole process: start-up, static stages, lay) and pipelay's own `time total`;
the accepted steps of the lay, its Newton iterations per step and the solves that failed and were
cut back. With --duration the lay stage is shortened (a quick run); the errors are then over that
shorter record, which is still in the waves' 20 s ramp when shorter than 20 s.

The touchdown x is the position of the contact node nearest the top (physics/seabed/seabed.cpp):
it moves in jumps of one element, so on a coarse mesh its error is of the order of an element's
length, whatever the time step. The end node follows the vessel (a prescribed motion, the same in
every variant), so the moving node compared is node C. With --plot FILE.png the error of the top
tension and of the touchdown x is drawn against wall time (log-log, one series per study; a
reference, with no error, has no point). Nothing is asserted: this is a measurement, to be quoted
with the machine it ran on (on a shared machine the wall times are noisy).
"""
import argparse
import bisect
import csv
import math
import os
import re
import subprocess
import tempfile
import time

from jlay_mesh import on_mesh

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENE = os.path.join(ROOT, "inputs", "paper", "jlay_dynamic_8_5.yaml")
STUDIES = ["time_step", "tolerance", "newton", "mesh", "effects"]
DEFAULT_TOLERANCES = {"relative_update_tolerance": 1e-8, "residual_tolerance": 1e-6}  # pipelay --help
TIME_STEPS = [0.4, 0.2, 0.1, 0.05, 0.025]
REFERENCE_TIME_STEP = 0.0125
MESHES = [10, 20, 40, 80]
REFERENCE_MESH = 160
BAND_WINDOW = 1.2  # s: the top tension's wave band (see errors)


def run(pipelay, text, workdir, tag):
    """Runs a scene given as text; returns its lay history and figures, or the reason it failed."""
    scene = os.path.join(workdir, tag + ".yaml")
    with open(scene, "w") as f:
        f.write(text)
    out = os.path.join(workdir, tag)
    start = time.perf_counter()
    done = subprocess.run([pipelay, scene, "--quiet", "-o", out], capture_output=True, text=True)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["(no message)"])[-1]
        return {"failed": "exit %d: %s" % (done.returncode, last[:300]), "wall": wall}
    total = re.search(r"^time total: ([0-9.eE+-]+) s", done.stdout, re.M)
    with open(os.path.join(out, "04_lay", "history.csv")) as f:
        history = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    steps = set()
    iterations = 0
    failed_solves = set()
    with open(os.path.join(out, "04_lay", "convergence.csv")) as f:
        for row in csv.DictReader(f):
            if int(row["iteration"]) > 0:
                iterations += 1
            if row["converged"] == "1":
                steps.add(row["step"])
            else:
                failed_solves.add((row["step"], row["load_factor"]))
    return {"history": history, "wall": wall, "total": float(total.group(1)) if total else float("nan"),
            "steps": len(steps), "iterations": iterations / max(len(steps), 1), "cut": len(failed_solves),
            "node": "pipe.node%d" % (elements(text) // 2)}


def elements(text):
    return int(re.search(r"elements: (\d+)", text).group(1))


def set_module_key(text, module, key, value):
    """Sets key: value in the one-line map `  module: {...}` of the scene's modules."""
    line = re.search(r"^  %s: \{(.*)\}$" % module, text, re.M)
    items = [item.strip() for item in line.group(1).split(",") if item.strip()]
    items = [item for item in items if not item.startswith(key + ":")] + ["%s: %s" % (key, value)]
    return text[:line.start()] + "  %s: {%s}" % (module, ", ".join(items)) + text[line.end():]


def set_solver_key(text, key, value):
    """Sets key: value in the scene's `solver:` block (one key per line), adding the block when it has none."""
    if not re.search(r"^solver:", text, re.M):
        return re.sub(r"^stages:", lambda m: "solver:\n  %s: %s\n" % (key, value) + m.group(0), text,
                      count=1, flags=re.M)
    if re.search(r"^  %s:" % key, text, re.M):
        return re.sub(r"^  %s: .*$" % key, "  %s: %s" % (key, value), text, count=1, flags=re.M)
    return re.sub(r"^solver:.*$", lambda m: m.group(0) + "\n  %s: %s" % (key, value), text, count=1,
                  flags=re.M)


def set_tolerances(text, relative, residual):
    """Sets the Newton tolerances in the scene's `solver:` block."""
    text = set_solver_key(text, "relative_update_tolerance", "%g" % relative)
    return set_solver_key(text, "residual_tolerance", "%g" % residual)


def newton(text):
    given = re.search(r"^  newton: (\w+)", text, re.M)
    return given.group(1) if given else "full"


def tolerances(text):
    found = dict(DEFAULT_TOLERANCES)
    for key in found:
        given = re.search(r"^  %s: ([0-9.eE+-]+)" % key, text, re.M)
        if given:
            found[key] = float(given.group(1))
    return found["relative_update_tolerance"], found["residual_tolerance"]


def mesh(text, n):
    return re.sub(r"history: \[.*\]", "history: [pipe.node%d]" % (n // 2), on_mesh(text, n))


def study(name, base):
    """The study's variants and its reference, as (label, scene text); grid: the compared times' spacing."""
    dt = float(re.search(r"time_step: ([0-9.]+)", base).group(1))
    if name == "time_step":
        def with_step(h):
            return re.sub(r"time_step: [0-9.]+", "time_step: %g" % h, base, count=1)
        variants = [("dt %g s%s" % (h, " (scene)" if h == dt else ""), with_step(h)) for h in TIME_STEPS]
        return variants, ("dt %g s" % REFERENCE_TIME_STEP, with_step(REFERENCE_TIME_STEP)), max(TIME_STEPS)
    if name == "tolerance":
        relative, residual = tolerances(base)
        variants = [("rel %g, res %g%s" % (relative * f, residual * f, " (scene)" if f == 1 else ""),
                     set_tolerances(base, relative * f, residual * f)) for f in (100, 10, 1, 0.01)]
        return variants[:-1], variants[-1], dt
    if name == "newton":
        relative, residual = tolerances(base)
        variants = [("newton: %s%s" % (kind, " (scene)" if kind == newton(base) else ""),
                     set_solver_key(base, "newton", kind)) for kind in ("full", "modified")]
        reference = set_tolerances(set_solver_key(base, "newton", "full"), relative * 0.01, residual * 0.01)
        return variants, ("newton: full, tolerances / 100", reference), dt
    if name == "mesh":
        return ([("%d elements%s" % (n, " (scene)" if n == elements(base) else ""), mesh(base, n)) for n in MESHES],
                ("%d elements" % REFERENCE_MESH, mesh(base, REFERENCE_MESH)), dt)
    variants = [("waves kinematics: exact", set_module_key(base, "waves", "kinematics", "exact")),
                ("buoyancy moments: false", set_module_key(base, "buoyancy", "moments", "false")),
                ("buoyancy area_mismatch: false", set_module_key(base, "buoyancy", "area_mismatch", "false")),
                ("added_mass_coefficient: 0", set_module_key(base, "hydrodynamics", "added_mass_coefficient", 0))]
    return variants, ("the scene as it is", base), dt


def on_grid(history, grid):
    """{k: row} for the rows at t = k * grid (a cut-back step's times in between are left out)."""
    rows = {}
    for row in history:
        k = round(row["time_s"] / grid)
        if k > 0 and abs(row["time_s"] - k * grid) < 1e-6 * grid:
            rows[k] = row
    return rows


def box_average(times, values, t, window):
    """The mean of a series over [t - window/2, t + window/2] (trapezoidal rule over its samples,
    each series at its own time step; linear between samples)."""
    a, b = t - 0.5 * window, t + 0.5 * window
    area = 0.0
    for i in range(max(bisect.bisect_right(times, a), 1), min(bisect.bisect_left(times, b) + 1, len(times))):
        t0, t1 = max(times[i - 1], a), min(times[i], b)
        if t1 <= t0:
            continue
        slope = (values[i] - values[i - 1]) / (times[i] - times[i - 1])
        v0 = values[i - 1] + slope * (t0 - times[i - 1])
        v1 = values[i - 1] + slope * (t1 - times[i - 1])
        area += 0.5 * (v0 + v1) * (t1 - t0)
    return area / window


def errors(result, reference, grid, ramp):
    """Largest differences from the reference over the times both have; rms ones after the ramp."""
    mine, ref = on_grid(result["history"], grid), on_grid(reference["history"], grid)
    common = sorted(set(mine) & set(ref))
    found = {"times": len(common)}
    for key, column in (("tension", "pipe_top_tension_kN"), ("touchdown", "pipe_touchdown_x_m")):
        values = [ref[k][column] for k in common]
        error = max(abs(mine[k][column] - ref[k][column]) for k in common)
        span = max(values) - min(values)
        found[key] = error
        settled = [k for k in common if k * grid > ramp] or common
        found[key + "_rms"] = math.sqrt(sum((mine[k][column] - ref[k][column]) ** 2 for k in settled) /
                                        len(settled))
        found[key + "_relative"] = error / span if span > 0 else float("nan")
    # The wave band's error: both top tensions averaged over BAND_WINDOW about each time after the
    # ramp, which keeps the waves' periods (5-20 s) and takes out the start's 3.7 Hz ringing (to
    # 7 %) that the reference keeps and HHT damps at the longer steps.
    end = min(result["history"][-1]["time_s"], reference["history"][-1]["time_s"]) - 0.5 * BAND_WINDOW
    band = [k for k in common if ramp + 0.5 * BAND_WINDOW <= k * grid <= end]
    series = [([row["time_s"] for row in h], [row["pipe_top_tension_kN"] for row in h])
              for h in (result["history"], reference["history"])]
    found["tension_band_rms"] = math.sqrt(sum(
        (box_average(*series[0], k * grid, BAND_WINDOW) - box_average(*series[1], k * grid, BAND_WINDOW)) ** 2
        for k in band) / len(band)) if band else float("nan")
    a, b = result["node"], reference["node"]
    found["node"] = max(math.sqrt(sum((mine[k]["%s_u%s_m" % (a, c)] - ref[k]["%s_u%s_m" % (b, c)]) ** 2
                                      for c in "xyz")) for k in common)
    return found


def print_table(name, rows, reference_label, reference):
    tension = [row["pipe_top_tension_kN"] for row in reference["history"]]
    touchdown = [row["pipe_touchdown_x_m"] for row in reference["history"]]
    print("\n%s (reference: %s, wall %.2f s, pipelay total %.2f s; top tension %.2f-%.2f kN, "
          "touchdown x %.2f-%.2f m)" % (name, reference_label, reference["wall"], reference["total"],
                                         min(tension), max(tension), min(touchdown), max(touchdown)))
    print("%-30s %10s %7s %9s %9s %10s %7s %9s %8s %6s %8s %6s %6s %4s" % (
        "variant", "tension kN", "of rng", "rms* kN", "band kN", "TDP x m", "of rng", "C |du| m", "wall s",
        "/ref", "total s", "steps", "it/st", "cut"))
    for label, result, error in rows:
        if "failed" in result:
            print("%-30s failed after %.2f s: %s" % (label, result["wall"], result["failed"]))
            continue
        print("%-30s %10.4g %6.2g%% %9.3g %9.3g %10.4g %6.2g%% %9.3g %8.2f %6.2f %8.2f %6d %6.2f %4d" % (
            label, error["tension"], 100 * error["tension_relative"], error["tension_rms"],
            error["tension_band_rms"], error["touchdown"],
            100 * error["touchdown_relative"], error["node"], result["wall"], result["wall"] / reference["wall"],
            result["total"],
            result["steps"], result["iterations"], result["cut"]))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pipelay", default=os.path.join(ROOT, "build", "pipelay"))
    parser.add_argument("--studies", nargs="+", choices=STUDIES, default=STUDIES)
    parser.add_argument("--duration", type=float, default=180.0, help="length of the lay stage, s")
    parser.add_argument("--plot", metavar="FILE.png", help="error against wall time (log-log)")
    args = parser.parse_args()
    if args.plot:
        from plotting import pyplot
        plt = pyplot()  # before the runs: it may start this script again under another Python
    base = open(SCENE).read()
    base = re.sub(r"duration: 180\b", "duration: %g" % args.duration, base, count=1)
    print("%s, lay stage %g s, %s" % (os.path.relpath(SCENE, ROOT), args.duration, args.pipelay))
    given = re.search(r"ramp: ([0-9.eE+-]+)", base)
    ramp = float(given.group(1)) if given else 0.0  # the sea's ramp-in, s
    series = {}
    with tempfile.TemporaryDirectory(prefix="pipelay_error_study_") as work:
        for name in args.studies:
            variants, (reference_label, reference_text), grid = study(name, base)
            reference = run(args.pipelay, reference_text, work, name + "_reference")
            if "failed" in reference:
                print("\n%s: the reference (%s) failed: %s" % (name, reference_label, reference["failed"]))
                continue
            rows = []
            for i, (label, text) in enumerate(variants):
                result = run(args.pipelay, text, work, "%s_%d" % (name, i))
                rows.append((label, result,
                             None if "failed" in result else errors(result, reference, grid, ramp)))
            print_table(name, rows, reference_label, reference)
            series[name] = [(result["wall"], error) for _, result, error in rows if error]

    if args.plot:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
        for ax, key, title in ((axes[0], "tension_relative", "top tension"),
                               (axes[1], "touchdown_relative", "touchdown x")):
            for name, points in series.items():
                points = [(wall, error[key]) for wall, error in points if error[key] > 0]
                if points:
                    style = "o" if name == "effects" else "o-"  # the effects are not a sequence
                    ax.loglog([p[0] for p in points], [p[1] for p in points], style, label=name)
            ax.set_xlabel("wall time [s]")
            ax.set_ylabel("max |error| / reference range")
            ax.set_title("%s, %g s of lay" % (title, args.duration))
            ax.grid(alpha=0.3, which="both")
            ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print("\nwrote %s" % args.plot)


if __name__ == "__main__":
    main()
