#!/usr/bin/env bash
# Restart on several ranks, and with another rank count: the dynamic J-lay (5 s of lay, a
# checkpoint every 20 steps) run on 2 ranks; resumed from its step-20 checkpoint on 2 ranks it
# must end with the same nodes.csv byte for byte, and on 1 rank (banded LU instead of GMRES, another
# partition) within 1e-12 of the coordinates' size. Run by ctest as `mpi.restart_ranks`.
# Usage: restart_ranks.sh PIPELAY MPIEXEC SCENE
set -euo pipefail
pipelay=$1 mpiexec=$2 scene=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
sed 's/duration: 180/duration: 5\n    checkpoint_every: 20/' "$scene" > "$work/lay.yaml"
checkpoint="$work/two/checkpoints/04_lay_step0000020.h5"
"$mpiexec" -np 2 --oversubscribe "$pipelay" --quiet "$work/lay.yaml" -o "$work/two" > "$work/two.log"
"$mpiexec" -np 2 --oversubscribe "$pipelay" --quiet "$work/lay.yaml" -o "$work/two_resumed" \
  --restart "$checkpoint" > "$work/two_resumed.log"
"$pipelay" --quiet "$work/lay.yaml" -o "$work/one_resumed" --restart "$checkpoint" > "$work/one.log"
cmp "$work/two/04_lay/nodes.csv" "$work/two_resumed/04_lay/nodes.csv"
echo "2 ranks, resumed on 2 ranks: nodes.csv identical"
# Columns 4-6 of nodes.csv are x, y, z.
paste -d, "$work/two/04_lay/nodes.csv" "$work/one_resumed/04_lay/nodes.csv" | awk -F, '
  NR == 1 { half = NF / 2; next }
  { for (c = 4; c <= 6; ++c) { d = $c - $(c + half); if (d < 0) d = -d; if (d > worst) worst = d
                               s = $c < 0 ? -$c : $c; if (s > size) size = s } ; rows++ }
  END { printf "resumed on 1 rank: %d nodes, largest difference %.3g m of %.3g m (%.3g relative)\n",
               rows, worst, size, worst / size
        exit !(rows > 0 && worst <= 1e-12 * size) }'
