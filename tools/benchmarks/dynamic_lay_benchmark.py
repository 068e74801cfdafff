#!/usr/bin/env python3
"""Speed of the paper's dynamic J-lay (inputs/paper/jlay_dynamic_8_5.yaml) and its cost per element.

    python3 tools/benchmarks/dynamic_lay_benchmark.py [--pipelay build/pipelay] [--elements 20 200 2000]
                                                      [--scene VARIANT.yaml]

--scene takes a variant of the scene instead (another solver setting, say, or an older binary's own
copy of the scene to compare with); --cores 1|2 and --cpu auto|any|N pass pipelay's options (one
thread or two; where the solver's thread runs: builds compared on the same CPU with --cpu N see
the same machine, as the sandbox's two vCPUs are at times not equally fast).

For each mesh the static stages are solved once; then the lay stage is run twice from the
checkpoint they leave (`--restart ... --from-stage lay`), with lay stages of different length
(D1 < D2 seconds at the scene's time step). The difference of the two runs' times is the cost of
D2 - D1 seconds of time stepping alone: start-up and restore cancel out, and the static stages
(whose run-to-run noise, at 10^4 elements seconds of cut-back-laden load steps, used to swamp the
difference) are not in it. Reports, per mesh:
  - the whole process's wall time for the full 180 s (20 elements only: the paper's case),
  - the time stepping per simulated 180 s and per step, and the real-time factor,
  - the cost per element per step (flat when the code scales linearly),
  - the Newton iterations per step of the longer lay run, and how many of them took a new tangent,
  - the split of the longer lay run's time over modules and solver (pipelay's own `time ...`
    lines).
Nothing is asserted: this is a measurement, to be quoted with the machine it ran on.

The finer meshes model the same pipe on the same seabed (tools/jlay_mesh.py: the seabed's
penalty, per node, scaled to the same stiffness per metre).
"""
import argparse
import csv
import glob
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from jlay_mesh import on_mesh  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCENE = os.path.join(ROOT, "inputs", "paper", "jlay_dynamic_8_5.yaml")


def run(pipelay, text, workdir, tag, extra=()):
    scene = os.path.join(workdir, tag + ".yaml")
    with open(scene, "w") as f:
        f.write(text)
    start = time.perf_counter()
    done = subprocess.run([pipelay, scene, "--quiet", "-o", os.path.join(workdir, tag)] + list(extra),
                          capture_output=True, text=True)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["(no message)"])[-1]
        raise SystemExit("%s: pipelay exited with %d: %s" % (tag, done.returncode, last[:400]))
    out = done.stdout
    wall = time.perf_counter() - start
    timers = dict(re.findall(r"^time (.+?): ([0-9.eE+-]+) s", out, re.M))
    return wall, {k: float(v) for k, v in timers.items()}


def newton_counts(output):
    """Newton iterations and new tangents per accepted step of a run's last stage (its
    convergence.csv: one row per iteration, iteration 0 being the step's start)."""
    stages = sorted(glob.glob(os.path.join(output, "[0-9][0-9]_*", "convergence.csv")))
    steps = iterations = tangents = 0
    with open(stages[-1]) as f:
        for row in csv.DictReader(f):
            if row["converged"] != "1":
                continue
            if row["iteration"] == "0":
                steps += 1
            else:
                iterations += 1
                tangents += row["new_tangent"] == "1"
    return iterations / steps, tangents / steps


def variant(text, elements, duration):
    text = re.sub(r"duration: 180\b", "duration: %g" % duration, on_mesh(text, elements), count=1)
    # Node D (history) must exist on every mesh: keep the history to the first node set.
    return re.sub(r"history: \[.*\]", "history: [pipe.start]", text)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pipelay", default=os.path.join(ROOT, "build", "pipelay"))
    parser.add_argument("--scene", default=SCENE, help="a variant of the J-lay scene (default: the paper's)")
    parser.add_argument("--elements", type=int, nargs="+", default=[20, 200, 2000])
    parser.add_argument("--repeat", type=int, default=3, help="best of this many runs")
    parser.add_argument("--cores", choices=["1", "2"],
                        help="pipelay's --cores (default: pipelay's own choice)")
    parser.add_argument("--cpu", help="pipelay's --cpu: auto, any or a CPU number (default: auto)")
    args = parser.parse_args()
    base = open(args.scene).read()
    cores = (["--cores", args.cores] if args.cores else []) + (["--cpu", args.cpu] if args.cpu else [])
    dt = float(re.search(r"time_step: ([0-9.]+)", base).group(1))
    with tempfile.TemporaryDirectory() as work:
        for n in args.elements:
            d1, d2 = (20.0, 180.0) if n <= 200 else (2.0, 12.0)
            run(args.pipelay, variant(base, n, d1), work, "s%d" % n, cores)  # the statics, once
            checkpoint = os.path.join(work, "s%d" % n, "checkpoints", "03_to_vessel_end.h5")
            lay = cores + ["--restart", checkpoint, "--from-stage", "lay"]
            best1 = best2 = whole = None
            for r in range(args.repeat):
                w1, t1 = run(args.pipelay, variant(base, n, d1), work, "a%d_%d" % (n, r), lay)
                w2, t2 = run(args.pipelay, variant(base, n, d2), work, "b%d_%d" % (n, r), lay)
                if best1 is None or w1 < best1[0]: best1 = (w1, t1)
                if best2 is None or w2 < best2[0]: best2 = (w2, t2)
                if n == 20:  # the paper's case, all of it
                    w, _ = run(args.pipelay, base, work, "w%d" % r, cores)
                    whole = w if whole is None else min(whole, w)
            steps = (d2 - d1) / dt
            stepping = best2[1]["total"] - best1[1]["total"]
            per_step = stepping / steps
            print("%d elements:" % n)
            if n == 20:
                print("  whole process, 180 s lay (wall, incl. start-up): %.3f s" % whole)
            print("  time stepping: %.3g s per step, %.3g s per 180 s (real-time factor %.0f)"
                  % (per_step, per_step * 180 / dt, dt / per_step))
            print("  per element per step: %.3g us" % (1e6 * per_step / n))
            iterations, tangents = newton_counts(os.path.join(work, "b%d_0" % n))
            print("  Newton per step: %.2f iterations, %.2f of them with a new tangent" % (iterations, tangents))
            total = best2[1]["total"]
            for name, seconds in sorted(best2[1].items(), key=lambda kv: -kv[1]):
                if name != "total" and seconds > 0.01 * total:
                    print("    %-24s %7.3f s (%4.1f %%)" % (name, seconds, 100 * seconds / total))


if __name__ == "__main__":
    main()
