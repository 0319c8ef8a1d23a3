#!/bin/sh
# CTest report_browser: a small study with its report, opened in headless Chromium
# (check_report.js). usage: test_report_browser.sh INTRUDE SCENARIO WORK_DIR
set -eu
intrude=$1 scenario=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work" && mkdir -p "$work"
"$intrude" run "$scenario" --out "$work/study" --quiet --set analysis.report=true
node "$here/check_report.js" "$work/study/report/index.html" "$work/report.png"
