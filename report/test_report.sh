#!/bin/sh
# Test of the report: synthetic analysis -> report; index.html and every figure's PNG (valid
# signature) and PDF exist; missing / empty inputs are skipped, not fatal; a missing or corrupt
# summary.json gives exit code 2 with one line naming the file.
#   sh report/test_report.sh            (from anywhere; PYTHON overrides /usr/bin/python3)
set -u
HERE=$(cd "$(dirname "$0")" && pwd)
PY=${PYTHON:-/usr/bin/python3}
TMP=$(mktemp -d "${TMPDIR:-/tmp}/intrude-report-test.XXXXXX")
trap 'rm -rf "$TMP"' EXIT
export MPLCONFIGDIR="$TMP/mpl"
FAILS=0
fail() { echo "FAIL: $*" >&2; FAILS=$((FAILS + 1)); }

FIGS="force_depth peak_vs_speed peak_morphology force_over_v0sq phi_center_edge f_over_fz
annulus flow_fields strip_profiles momentum force_vs_moving_mass bed_slice"

is_png() {  # the 8-byte PNG signature 89 50 4E 47 0D 0A 1A 0A
    [ -s "$1" ] && [ "$(od -An -tx1 -N8 "$1" | tr -d ' \n')" = "89504e470d0a1a0a" ]
}
is_pdf() { [ -s "$1" ] && [ "$(head -c 5 "$1")" = "%PDF-" ]; }

# 1. full synthetic analysis: every figure drawn
"$PY" "$HERE/make_synthetic_analysis.py" "$TMP/full" >/dev/null || fail "synthetic generator failed"
out=$("$PY" "$HERE/intrude_report.py" "$TMP/full" 2>"$TMP/err1"); rc=$?
[ $rc -eq 0 ] || { fail "report exit code $rc"; cat "$TMP/err1" >&2; }
[ "$out" = "$TMP/full/report/index.html" ] || fail "stdout was '$out', expected the index path"
[ -s "$TMP/full/report/index.html" ] || fail "index.html missing"
for f in $FIGS; do
    is_png "$TMP/full/report/$f.png" || fail "$f.png missing or not a PNG"
    is_pdf "$TMP/full/report/$f.pdf" || fail "$f.pdf missing or not a PDF"
    grep -q "src=\"$f.png\"" "$TMP/full/report/index.html" || fail "index.html does not show $f.png"
done
grep -q "Not drawn" "$TMP/full/report/index.html" && fail "a figure was skipped on full synthetic data"
[ -s "$TMP/err1" ] && { fail "stderr not empty on full synthetic data"; cat "$TMP/err1" >&2; }
grep -q "&#10003;" "$TMP/full/report/index.html" || fail "table has no pass mark"
# table.md: the same results table as index.html, one Markdown row per row of summary.json's table
"$PY" - "$TMP/full" <<'PY' || fail "table.md does not hold the summary's table"
import json, sys
root = sys.argv[1]
rows = json.load(open(root + "/analysis/summary.json"))["table"]
md = open(root + "/report/table.md").read().split("\n\n")[0].splitlines()
assert md[0].startswith("| quantity | ours | paper | pass |"), md[0]
assert len(md) == len(rows) + 2, (len(md), len(rows))
assert any("| pass |" in line for line in md[2:])
PY

# 2. missing and empty inputs: skipped with a line, exit 0
"$PY" "$HERE/make_synthetic_analysis.py" "$TMP/part" >/dev/null
rm "$TMP/part/analysis/statistics.csv" "$TMP/part/analysis/slices.csv"
: > "$TMP/part/analysis/strips.csv"
head -1 "$TMP/part/analysis/peak_morphology.csv" > "$TMP/part/analysis/pm" &&
    mv "$TMP/part/analysis/pm" "$TMP/part/analysis/peak_morphology.csv"
"$PY" "$HERE/intrude_report.py" "$TMP/part" >/dev/null 2>"$TMP/err2"; rc=$?
[ $rc -eq 0 ] || { fail "partial inputs: exit code $rc"; cat "$TMP/err2" >&2; }
for f in phi_center_edge annulus momentum force_vs_moving_mass bed_slice strip_profiles peak_morphology; do
    grep -q "id=\"$f\">Not drawn" "$TMP/part/report/index.html" || fail "$f not reported as skipped"
done
for f in force_depth peak_vs_speed f_over_fz flow_fields; do
    is_png "$TMP/part/report/$f.png" || fail "partial inputs: $f.png missing"
done

# 3. summary.json missing / corrupt: exit 2, one line naming the file
mkdir -p "$TMP/none/analysis"
"$PY" "$HERE/intrude_report.py" "$TMP/none" >/dev/null 2>"$TMP/err3"; rc=$?
[ $rc -eq 2 ] || fail "missing summary.json: exit code $rc, expected 2"
[ "$(wc -l < "$TMP/err3")" -eq 1 ] && grep -q "summary.json" "$TMP/err3" || fail "missing summary.json: stderr '$(cat "$TMP/err3")'"
printf '{"inputs": {' > "$TMP/none/analysis/summary.json"
"$PY" "$HERE/intrude_report.py" "$TMP/none" >/dev/null 2>"$TMP/err4"; rc=$?
[ $rc -eq 2 ] || fail "corrupt summary.json: exit code $rc, expected 2"
[ "$(wc -l < "$TMP/err4")" -eq 1 ] && grep -q "summary.json" "$TMP/err4" || fail "corrupt summary.json: stderr '$(cat "$TMP/err4")'"

# 4. summary.json alone (every CSV missing, nulls everywhere): still a page, exit 0
printf '{"inputs": {"phi0": null}, "speeds": [], "peak_law": {"prefactor": null}, "table": [{"quantity": "alpha", "ours": null, "pass": null}]}' \
    > "$TMP/none/analysis/summary.json"
"$PY" "$HERE/intrude_report.py" "$TMP/none" >/dev/null 2>"$TMP/err5"; rc=$?
[ $rc -eq 0 ] || { fail "summary only: exit code $rc"; cat "$TMP/err5" >&2; }
[ "$(grep -c 'Not drawn' "$TMP/none/report/index.html")" -eq 12 ] || fail "summary only: expected 12 skipped figures"

if [ $FAILS -eq 0 ]; then echo "test_report: all checks passed"; exit 0; fi
echo "test_report: $FAILS check(s) failed" >&2
exit 1
