#!/usr/bin/env bash
# The deciding experiment of fast-preparation.md: a second roth2021 bed by the default protocol
# (seed 2022 instead of 2021), and the rod at 0.2 m/s to 3 cm at realization places 1 and 2, to
# measure the scatter *between beds* of the early column v_z and the force. One thread each
# (docs/performance.md, "Two teams on two cores"); every step resumes if stopped.
#     docs/results/fast-preparation/second-default-bed.sh [OUT]     # OUT: runs/seed2
set -euo pipefail
cd "$(dirname "$0")/../../.."
intrude=${INTRUDE:-build/release/intrude}
out=${1:-runs/seed2}
mkdir -p "$out"
sets=(--set seed=2022 --threads 1 --quiet)
nice -n 10 "$intrude" run examples/roth2021.toml --prepare-only --out "$out/study" --resume "${sets[@]}"
for n in 1 2; do
  nice -n 10 "$intrude" run examples/roth2021.toml --out "$out/study" --resume --speed-index "$n" "${sets[@]}"
done
