#!/usr/bin/env bash
# Checks that every C++ file is formatted by .clang-format (clang-format 14,
# Debian 12); run `clang-format -i FILE` to fix. Lists the offending files.
set -euo pipefail
cd "$(dirname "$0")/.."
files=$(git ls-files '*.cc' '*.hh')
if ! clang-format --dry-run --Werror $files 2> /tmp/contactmg_format.log; then
  grep -o '^[^:]*\.\(cc\|hh\)' /tmp/contactmg_format.log | sort -u | sed 's/^/not formatted: /' >&2
  exit 1
fi
echo "format: $(echo "$files" | wc -l) files formatted by .clang-format"
