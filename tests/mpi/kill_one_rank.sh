#!/usr/bin/env bash
# kill -9 of one rank (issue 30): tiny_run's study on 3 ranks under mpirun, one rank other than
# rank 0 killed once a run checkpoint exists; the job must end (no rank left hanging), the last
# complete checkpoint must stay valid, and the study resumed on 2 ranks must end with the bytes
# of a one-rank run never interrupted.
#   tests/mpi/kill_one_rank.sh INTRUDE MPIRUN_PREFIX...
set -euo pipefail
intrude=$1; shift
prefix=("$@")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scenario=$here/../data/tiny_run.toml
"$intrude" run "$scenario" --quiet --threads 1 --out "$work/whole" --set run.checkpoint_wall_interval=0
sets=(--quiet --threads 1 --out "$work/cut" --set run.checkpoint_interval=0.001)
"${prefix[@]}" 3 "$intrude" run "$scenario" "${sets[@]}" > "$work/killed.log" 2>&1 &
job=$!
victim=
for _ in $(seq 6000); do
  if [ -f "$work/cut/v1.000/run.checkpoint" ]; then
    for pid in $(pgrep -f "intrude run $scenario" || true); do
      if tr '\0' '\n' < "/proc/$pid/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=2"; then victim=$pid; fi
    done
    [ -n "$victim" ] && break
  fi
  sleep 0.01
done
[ -n "$victim" ] || { echo "kill_one_rank: no rank 2 found with a checkpoint written"; cat "$work/killed.log"; exit 1; }
kill -9 "$victim"
status=0
timeout 120 tail --pid="$job" -f /dev/null || { echo "kill_one_rank: the job still runs 120 s after rank 2 was killed"; exit 1; }
wait "$job" || status=$?
[ "$status" -ne 0 ] || { echo "kill_one_rank: the job ended with 0 after a rank was killed"; exit 1; }
[ ! -f "$work/cut/v2.000/run.json" ] || { echo "kill_one_rank: the study finished before the kill took effect"; exit 1; }
"${prefix[@]}" 2 "$intrude" run "$scenario" "${sets[@]}" --resume
for f in v1.000/force.csv v2.000/force.csv v1.000/statistics.csv v2.000/statistics.csv bed.checkpoint summary.json analysis/summary.json; do
  cmp -s "$work/whole/$f" "$work/cut/$f" || { echo "kill_one_rank: $f differs from the uninterrupted run"; exit 1; }
done
echo "rank 2 killed (exit $status), resumed on 2 ranks: the uninterrupted run's bytes"
