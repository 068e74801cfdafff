#!/usr/bin/env python3
"""Where one time step of the dynamic J-lay goes, in instructions, function by function.

    python3 tools/benchmarks/step_profile.py --pipelay BUILD/pipelay [--scene VARIANT.yaml]
                                             [--from 10] [--to 40] [--top 25] [--keep DIR]

Wall times on a shared 2-core VM drift by 15-40 % from hour to hour; instruction counts do not, so
a change of 1 % shows. The lay stage is run twice under callgrind from the checkpoint its static
stages leave (`--restart ... --from-stage lay`), lasting FROM and TO seconds: the difference of
the two runs' counts over the steps between is the cost of a step, without start-up, restore or
the static stages. Reported for the main thread (the background threads that write frames and
checkpoints are not on the solver's path):
  - the instructions per step, and per step for the parts of a step (inclusive: each with what it
    calls): the Newton solve and within it the evaluations (each module's contributions), the
    linear solves (factorisation, solves, their backward-error check); the sea's sampling at the
    step's start; the work on an accepted step (checks, element results, history, output);
  - the functions that cost most per step on their own (exclusive).
Nothing is asserted: this is a measurement, to be quoted with the build it ran on.

Needs valgrind (`apt-get install valgrind`), which cannot run AVX-512: configure the build with
`-DPIPELAY_X86_64_LEVEL=3` (x86-64-v3; the default x86-64-v4 build stops with SIGILL under
valgrind). A lay step under callgrind takes ~50x its native time: the default 30 s of lay (300
steps) take a minute or two.
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dynamic_lay_benchmark import SCENE, run  # noqa: E402

# The parts of a step: a label and the function (inclusive cost) that holds it.
PARTS = [
    ("time step, all of it", "StageRunner::runDynamic"),
    ("  Newton solve", "NewtonSolver::solve"),
    ("    evaluations (residual, tangent)", "StaticProblem::evaluate("),
    ("      beam", "CorotationalBeam::addContributions"),
    ("      hydrodynamics", "Hydrodynamics::addContributions"),
    ("      buoyancy", "Buoyancy::addContributions"),
    ("      gravity", "Gravity::addContributions"),
    ("      seabed", "Seabed::addContributions"),
    ("      inertia (HHT)", "StaticProblem::addInertia"),
    ("    factorisations", "BandedLows::initialize"),
    ("    solves", "BlockTridiagonalLu::solve("),
    ("    solves' backward-error check", "BlockTridiagonalLu::residual"),
    ("  step start: sea sampling, constraints", "StaticProblem::setStep"),
    ("  accepted step: checks", "StageRunner::accept"),
    ("  accepted step: element results", "StaticProblem::elementResults"),
    ("  accepted step: history, envelope", "StageRunner::recordHistory"),
    ("  accepted step: module history", "StaticProblem::commit"),
]


def lay_variant(text, duration):
    changed, n = re.subn(r"(type: dynamic\n(?:\s+[a-z_]+:.*\n)*?\s+duration: )[0-9.eE+-]+",
                         r"\g<1>%g" % duration, text, count=1)
    if n != 1:
        raise SystemExit("step_profile: no dynamic stage with a duration in the scene")
    return changed


def costs(outfile, inclusive):
    """Per function name: its instructions in a callgrind output file. Exclusive costs add up over
    the entries of a function (a -g build lists the code inlined from each header apart);
    inclusive ones are the largest entry's (callgrind_annotate lists a function's inclusive cost
    under more than one spelling of its file)."""
    done = subprocess.run(["callgrind_annotate", "--auto=no", "--threshold=100",
                           "--inclusive=" + ("yes" if inclusive else "no"), outfile],
                          capture_output=True, text=True, check=True)
    out = {}
    for line in done.stdout.splitlines():
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+(.*)$", line)
        if not m or "PROGRAM TOTALS" in line:
            continue
        name = re.sub(r"\s*\[/.*\]$", "", m.group(2)).strip()
        name = re.sub(r"^[^ :]*:(?!:)", "", name)  # "file:function" -> "function"
        value = int(m.group(1).replace(",", ""))
        out[name] = max(out.get(name, 0), value) if inclusive else out.get(name, 0) + value
    return out


def total(outfile):
    with open(outfile) as f:
        for line in f:
            if line.startswith(("summary:", "totals:")):
                return int(line.split()[1])
    raise SystemExit("step_profile: no totals in " + outfile)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--pipelay", required=True, help="an x86-64-v3 build (see above)")
    parser.add_argument("--scene", default=SCENE, help="the J-lay scene or a variant of it")
    parser.add_argument("--from", dest="first", type=float, default=10.0, help="s of lay, shorter run")
    parser.add_argument("--to", dest="last", type=float, default=40.0, help="s of lay, longer run")
    parser.add_argument("--top", type=int, default=25, help="functions listed")
    parser.add_argument("--keep", metavar="DIR", help="keep the runs (callgrind files) in DIR")
    args = parser.parse_args()
    if not args.last > args.first:
        raise SystemExit("step_profile: --to must exceed --from")
    base = open(args.scene).read()
    dt = float(re.search(r"time_step: ([0-9.eE+-]+)", base).group(1))
    steps = round((args.last - args.first) / dt)
    with tempfile.TemporaryDirectory() as temporary:
        work = args.keep or temporary
        os.makedirs(work, exist_ok=True)
        run(args.pipelay, lay_variant(base, args.first), work, "statics")  # the checkpoint, once
        restart = ["--restart", os.path.join(work, "statics", "checkpoints", "03_to_vessel_end.h5"),
                   "--from-stage", "lay"]
        files = []
        for tag, duration in (("short", args.first), ("long", args.last)):
            scene = os.path.join(work, tag + ".yaml")
            with open(scene, "w") as f:
                f.write(lay_variant(base, duration))
            out = os.path.join(work, tag + ".callgrind")
            done = subprocess.run(["valgrind", "--tool=callgrind", "--separate-threads=yes",
                                   "--callgrind-out-file=" + out, args.pipelay, scene, "--quiet",
                                   "-o", os.path.join(work, tag)] + restart,
                                  capture_output=True, text=True)
            if done.returncode == -4:  # SIGILL
                raise SystemExit("step_profile: %s stopped at an instruction valgrind cannot run: an "
                                 "x86-64-v4 (AVX-512) build? Configure one with "
                                 "-DPIPELAY_X86_64_LEVEL=3" % args.pipelay)
            if done.returncode != 0:
                last = (done.stderr.strip().splitlines() or ["(no message)"])[-1]
                raise SystemExit("step_profile: %s run failed (%d): %s" % (tag, done.returncode, last[:300]))
            files.append(out + "-01")  # thread 1: the main thread
        per_step = (total(files[1]) - total(files[0])) / steps

        def step_costs(inclusive):  # per function: the longer run's count less the shorter's
            short, longer = (costs(f, inclusive) for f in files)
            return {name: (value - short.get(name, 0)) / steps for name, value in longer.items()}

        inc, exc = step_costs(True), step_costs(False)
    print("%s, %d steps (%g-%g s of lay): %.0f instructions per step on the main thread"
          % (os.path.basename(args.scene), steps, args.first, args.last, per_step))
    print("\nparts of a step (inclusive)")
    for label, function in PARTS:
        value = sum(v for k, v in inc.items() if function in k)
        print("  %-44s %9.0f  %5.1f %%" % (label, value, 100 * value / per_step))
    print("\nfunctions per step, on their own (exclusive)")
    for name, value in sorted(exc.items(), key=lambda kv: -kv[1])[:args.top]:
        print("  %9.0f  %s" % (value, name[:130]))


if __name__ == "__main__":
    main()
