#!/usr/bin/env bash
# `mpirun -np N intrude run` (issue 30): tiny_run's study, its preparation whole on every rank
# and each run split over the N ranks, against the same build on one rank without mpirun:
# every output file the same bytes (bed.json's and run.json's wall times and the split's
# record aside), and the split real (every rank owned grains).
#   tests/mpi/run_over_ranks.sh INTRUDE MPIRUN_PREFIX... -- N THREADS
set -euo pipefail
intrude=$1; shift
prefix=()
while [ "$1" != "--" ]; do prefix+=("$1"); shift; done
shift
ranks=$1 threads=$2
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scenario=$here/../data/tiny_run.toml
"$intrude" run "$scenario" --quiet --threads 1 --out "$work/one"
"${prefix[@]}" "$ranks" "$intrude" run "$scenario" --quiet --threads "$threads" --out "$work/many"
/usr/bin/python3 - "$work/one" "$work/many" "$ranks" <<'PY'
import json, os, sys
one, many, ranks = sys.argv[1], sys.argv[2], int(sys.argv[3])
def files(root):
    out = {}
    for d, _, names in os.walk(root):
        for n in names:
            p = os.path.join(d, n)
            b = open(p, "rb").read()
            if n in ("bed.json", "run.json"):
                j = json.loads(b)
                for k in ("wall_s", "preparation_wall_s", "own_grains_per_rank_at_start"):
                    j.pop(k, None)
                b = json.dumps(j, sort_keys=True).encode()
            out[os.path.relpath(p, root)] = b
    return out
a, b = files(one), files(many)
if sorted(a) != sorted(b):
    sys.exit(f"different files: {sorted(set(a) ^ set(b))}")
bad = [k for k in a if a[k] != b[k]]
if bad:
    sys.exit(f"different bytes over {ranks} ranks: {bad}")
for d in ("v1.000", "v2.000"):
    run = json.load(open(os.path.join(many, d, "run.json")))
    own = run.get("own_grains_per_rank_at_start", [])
    if len(own) != ranks or min(own) <= 0 or sum(own) != run["n_grains"]:
        sys.exit(f"{d}: the grains were not split over {ranks} ranks: {own}")
print(f"{len(a)} files, the same bytes over {ranks} ranks")
PY
