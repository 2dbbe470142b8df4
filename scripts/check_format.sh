#!/usr/bin/env bash
# Formatting check: clang-format --dry-run --Werror (the style in .clang-format) over every tracked
# C++ file (*.cpp, *.hpp, *.h, *.cpp.in, *.hpp.in). Exits 1 naming each file that is not formatted,
# 0 when all are. CLANG_FORMAT selects the binary (default: clang-format; Debian 12: 14.0.6).
# A stage of .ci/run (after set-up, which installs clang-format).
set -euo pipefail
cd "$(dirname "$0")/.."
clang_format=${CLANG_FORMAT:-clang-format}
command -v "$clang_format" >/dev/null || { echo "check_format: $clang_format not found (apt-get install clang-format)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.cpp.in' '*.hpp.in')
bad=0
for f in "${files[@]}"; do
  if ! "$clang_format" --style=file --dry-run --Werror "$f" >/dev/null 2>&1; then
    echo "check_format: not formatted: $f (clang-format -i $f)"
    bad=$((bad + 1))
  fi
done
if ((bad > 0)); then
  echo "check_format: $bad of ${#files[@]} files not formatted" >&2
  exit 1
fi
echo "check_format: all ${#files[@]} files formatted"
