#!/bin/sh
# scripts/campaign end to end on the tiny scenario (2 speeds x 2 realizations), in a temporary
# root: the bed rained and recorded, every task's small outputs and task.json copied (no
# checkpoints, no VTU), --plan counting them, --verify reproducing them byte for byte and
# catching a changed byte, a partial set analysed with its missing task listed, and another
# bed refused.   sh test_campaign.sh INTRUDE REPO
set -u
INTRUDE=$1
REPO=$2
TMP=$(mktemp -d "${TMPDIR:-/tmp}/intrude-campaign-test.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
FAILS=0
fail() { echo "FAIL: $*" >&2; FAILS=$((FAILS + 1)); }
export CAMPAIGN_ROOT="$TMP" CAMPAIGN_BINARY="$INTRUDE"
COMMIT=$("$INTRUDE" --version | sed -n 's/^commit //p')
R="$TMP/docs/results/tiny"
mkdir -p "$R"
cat > "$R/campaign.json" <<JSON
{"name": "tiny", "scenario": "tests/data/tiny_run.toml", "commit": "$COMMIT", "same_bytes_as": [],
 "sets": ["intruder.realizations=2", "run.snapshot_depths=[0.002]"], "order": [3, 0, 1, 2]}
JSON
campaign() { python3 "$REPO/scripts/campaign" "$@"; }

campaign tiny --budget-min 60 --threads 2 > "$TMP/log1" 2>&1 || { fail "the campaign exited $?"; cat "$TMP/log1" >&2; }
for d in v1.000 v1.000_r1 v2.000 v2.000_r1; do
  [ -s "$R/$d/force.csv" ] && [ -s "$R/$d/run.json" ] && [ -s "$R/$d/task.json" ] || fail "$d: outputs not copied"
done
[ -z "$(find "$R" -name '*.checkpoint*' -o -name '*.vtu' -o -name '*.pvd')" ] || fail "checkpoints or VTU copied: $(find "$R" -name '*.vtu' | head -1)"
[ -n "$(find "$TMP/runs" -name '*.vtu' | head -1)" ] || fail "the run wrote no snapshot, so the VTU check above proved nothing"
[ -s "$R/bed.json" ] && [ -s "$R/summary.json" ] || fail "bed.json or summary.json not copied"
python3 - "$R" <<'PY' || fail "campaign.json's bed or task.json's record is wrong"
import json, sys
r = sys.argv[1]
c = json.load(open(r + "/campaign.json"))
bed = c["bed"]
assert len(bed["bed_checksum"]) == 16 and bed["n_grains"] > 100, bed
for k, d in enumerate(["v1.000", "v1.000_r1", "v2.000", "v2.000_r1"]):
    t = json.load(open(f"{r}/{d}/task.json"))
    run = json.load(open(f"{r}/{d}/run.json"))
    assert t["speed_index"] == k == run["speed_index"], (t, run["speed_index"])
    assert t["bed_checksum"] == bed["bed_checksum"] == run["bed_checksum"], (t, run)
    assert t["commit"] == run["commit"] and t["wall_s"] > 0
PY
# the order was kept: task 3 first
grep -m1 "task [0-9]" "$TMP/log1" | grep -q "task 3 " || fail "the first task run was not the order's first: $(grep -m1 'task [0-9]' "$TMP/log1")"

campaign tiny --plan > "$TMP/plan" 2>&1 || fail "--plan exited $?"
grep -q "4 of 4 tasks done" "$TMP/plan" || fail "--plan: $(head -1 "$TMP/plan")"

campaign tiny --verify 4 --seed 1 > "$TMP/verify" 2>&1 || { fail "--verify of untouched tasks exited $?"; cat "$TMP/verify" >&2; }
grep -q "reproduced byte for byte" "$TMP/verify" || fail "--verify: no verdict"
cp "$R/v2.000/force.csv" "$TMP/force.keep"
sed -i '3s/,0,/,1,/; 3s/\([0-9]\)$/\19/' "$R/v2.000/force.csv"
cmp -s "$R/v2.000/force.csv" "$TMP/force.keep" && fail "the tampering changed nothing"
campaign tiny --verify 4 --seed 1 > "$TMP/verify2" 2>&1 && fail "--verify missed a changed force.csv"
grep -q "v2.000/force.csv: DIFFERENT" "$TMP/verify2" || fail "--verify did not name the changed file: $(tail -2 "$TMP/verify2")"
cp "$TMP/force.keep" "$R/v2.000/force.csv"

"$INTRUDE" analyze "$R" 2> "$TMP/a1" || fail "analyze of the whole campaign exited $?: $(cat "$TMP/a1")"
python3 -c "import json,sys; m=json.load(open('$R/analysis/summary.json'))['missing_tasks']; sys.exit(m != [])" || fail "missing_tasks not [] when complete"
rm -r "$R/v1.000_r1"
"$INTRUDE" analyze "$R" 2> "$TMP/a2" || fail "analyze of a partial campaign exited $?: $(cat "$TMP/a2")"
python3 -c "import json,sys; m=json.load(open('$R/analysis/summary.json'))['missing_tasks']; sys.exit(m != [1])" || fail "missing_tasks is not [1]"

python3 - "$R/campaign.json" <<'PY'
import json, sys
c = json.load(open(sys.argv[1])); c["bed"]["bed_checksum"] = "0123456789abcdef"; json.dump(c, open(sys.argv[1], "w"))
PY
campaign tiny --budget-min 60 > "$TMP/log2" 2>&1; rc=$?
[ $rc -eq 2 ] || fail "another bed: exit $rc, expected 2"
grep -q "checksum" "$TMP/log2" || fail "another bed: $(tail -1 "$TMP/log2")"
[ -e "$R/v1.000_r1" ] && fail "a task ran on another bed"

# "bed_from": a plate campaign on the tiny campaign's bed copies it in rather than raining its
# own, and its task records that bed's checksum.
P="$TMP/docs/results/tiny-plate"
mkdir -p "$P"
cat > "$P/campaign.json" <<JSON
{"name": "tiny-plate", "scenario": "tests/data/tiny_plate.toml", "commit": "$COMMIT", "same_bytes_as": [],
 "sets": ["run.snapshot_depths=[0.002]"], "bed_from": "tiny"}
JSON
campaign tiny-plate --budget-min 60 --threads 2 > "$TMP/log3" 2>&1 || { fail "the bed_from campaign exited $?"; cat "$TMP/log3" >&2; }
grep -q "raining" "$TMP/log3" && fail "the bed_from campaign rained its own bed"
grep -q "copied into" "$TMP/log3" || fail "the bed_from campaign did not copy the bed: $(tail -2 "$TMP/log3")"
[ -s "$P/v1.000/force.csv" ] || fail "the bed_from campaign's task has no force.csv"
python3 - "$P" "$TMP/runs/campaign/tiny" <<'PY' || fail "the bed_from campaign's task is not on the shared bed"
import json, sys
t = json.load(open(sys.argv[1] + "/v1.000/task.json"))
shared = json.load(open(sys.argv[2] + "/bed.json"))
assert t["bed_checksum"] == json.load(open(sys.argv[1] + "/campaign.json"))["bed"]["bed_checksum"], t
assert json.load(open(sys.argv[1] + "/bed.json"))["n_grains"] == shared["n_grains"]
PY
campaign tiny-plate tiny --plan > "$TMP/plan2" 2>&1 || fail "--plan of two campaigns exited $?"
grep -q "tiny-plate: 1 of 1 tasks done" "$TMP/plan2" && grep -q "tiny: " "$TMP/plan2" || fail "--plan of two campaigns: $(cat "$TMP/plan2")"
# --until: a time already past (a minute ago: its next occurrence is 24 h ahead), or not a time, is
# refused with exit 2 before anything runs; a time just after midnight is tomorrow's, and accepted.
past=$(date -u -d '1 minute ago' +%H:%M)
campaign tiny --until "$past" --plan > "$TMP/until1" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "has passed" "$TMP/until1" || fail "--until $past: exit $rc, $(tail -1 "$TMP/until1")"
soon=$(date -u -d '3 hours' +%H:%M)
campaign tiny --until "$soon" --plan > "$TMP/until3" 2>&1 || fail "--until $soon (3 h ahead): $(tail -1 "$TMP/until3")"
campaign tiny --until 25:99 --plan > "$TMP/until2" 2>&1; rc=$?
[ $rc -eq 2 ] && grep -q "HH:MM" "$TMP/until2" || fail "--until 25:99: exit $rc, $(tail -1 "$TMP/until2")"

[ $FAILS -eq 0 ] && echo "test_campaign: all checks passed"
exit $FAILS
