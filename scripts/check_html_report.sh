#!/usr/bin/env bash
# Renders the HTML report of `grainscale plan` (embedded default scene) in headless Chromium and
# writes a screenshot, to check by eye that the page and both SVG charts render with no network.
# Needs Debian's `chromium` (apt-get install -y chromium); not part of setup.sh or CTest (the
# CTest case test_plan_cli checks the HTML structurally).
# Usage: scripts/check_html_report.sh [SCREENSHOT.png]   (default: docs/plan_report_screenshot.png)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/plan_report_screenshot.png}
cli=build/release/cli/grainscale
[ -x "$cli" ] || { echo "check_html_report: build first (scripts/setup.sh)" >&2; exit 1; }
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "check_html_report: chromium not found; apt-get install -y chromium" >&2; exit 1; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cli" plan --format html --output "$work/plan.html"
"$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
  --disable-background-networking --disable-component-update --disable-sync \
  --user-data-dir="$work/profile" --screenshot="$work/shot.png" --window-size=1200,2000 \
  "file://$work/plan.html" >"$work/chromium.log" 2>&1 || { cat "$work/chromium.log" >&2; exit 1; }
[ -s "$work/shot.png" ] || { echo "check_html_report: no screenshot written" >&2; cat "$work/chromium.log" >&2; exit 1; }
cp "$work/shot.png" "$out"
echo "check_html_report: $out ($(stat -c %s "$out") bytes) from $work/plan.html"
