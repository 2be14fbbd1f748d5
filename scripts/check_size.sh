#!/usr/bin/env bash
# The size rules of the style guide (docs/LAYOUT.md, "Where to change what"): no source file over 500
# lines and no function over 100 lines outside tests/. Prints each offender and exits 1 if any.
# Needs universal-ctags (scripts/setup.sh installs it). Usage: scripts/check_size.sh [max_file] [max_function]
set -euo pipefail
cd "$(dirname "$0")/.."
max_file=${1:-500}
max_fn=${2:-100}
command -v ctags >/dev/null || { echo "check_size: needs universal-ctags (scripts/setup.sh)" >&2; exit 2; }
dirs=(app core render scene bench python)
bad=0
while read -r n f; do
  if [ "$n" -gt "$max_file" ]; then echo "file over $max_file lines: $f ($n)"; bad=1; fi
done < <(find "${dirs[@]}" -name '*.cpp' -o -name '*.h' | xargs wc -l | grep -v ' total$')
while IFS=$'\t' read -r n f name; do
  echo "function over $max_fn lines: $f $name ($n)"; bad=1
done < <(ctags -R --languages=C++ --kinds-C++=f --fields=+ne --extras=-F -f - "${dirs[@]}" 2>/dev/null |
         awk -F'\t' -v max="$max_fn" '{ln=0; en=0; for (i = 4; i <= NF; ++i) { if ($i ~ /^line:/) ln = substr($i, 6); if ($i ~ /^end:/) en = substr($i, 5) }
              if (en - ln + 1 > max) printf "%d\t%s\t%s\n", en - ln + 1, $2, $1}' | sort -rn)
if [ "$bad" -eq 0 ]; then echo "check_size: no file over $max_file lines, no function over $max_fn lines in ${dirs[*]}"; fi
exit $bad
