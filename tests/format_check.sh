#!/usr/bin/env bash
# Every C++ source the project owns is formatted as .clang-format says (third-party code lives
# outside these folders). Lists the files that are not, and how to fix them.
set -euo pipefail
cd "${1:-$(dirname "$0")/..}"
clang_format=${CLANG_FORMAT:-clang-format}
mapfile -t files < <(find renderer server client tests bench fuzz -type f \
                          \( -name '*.cpp' -o -name '*.h' \) | sort)
bad=()
for f in "${files[@]}"; do
    "$clang_format" --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if ((${#bad[@]})); then
    printf 'not formatted: %s\n' "${bad[@]}"
    echo "fix with: $clang_format -i ${bad[*]}"
    exit 1
fi
echo "format: ${#files[@]} files clean"
