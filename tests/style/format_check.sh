#!/usr/bin/env bash
# Fails on any C++ file of the tree that clang-format-14 (the repository's .clang-format)
# would change, and lists them with the command that fixes them.
set -euo pipefail
root=${1:?usage: format_check.sh SOURCE_DIR}
cd "$root"
command -v clang-format-14 >/dev/null || { echo "clang-format-14 missing: run deploy/install-deps.sh"; exit 1; }
bad=()
while IFS= read -r -d '' f; do
  clang-format-14 --dry-run --Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done < <(find idl envsim replay learner actors deploy python tests -name build -prune -o \( -name '*.cc' -o -name '*.h' \) -print0)
if (( ${#bad[@]} > 0 )); then
  echo "format_check: ${#bad[@]} file(s) differ from .clang-format:"
  printf '  %s\n' "${bad[@]}"
  echo "fix: clang-format-14 -i ${bad[*]}"
  exit 1
fi
echo "format_check: every C++ file is formatted"
