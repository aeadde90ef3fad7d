#!/usr/bin/env bash
# The tables of docs/performance.md, measured side by side in one run:
#
#   bash benches/performance.sh [BEFORE [ROUNDS]]
#
# criterion in-process times (`cargo bench --bench critical`), batch throughput over the
# 100 wide-box vehicles (`cargo bench --bench batch`) and, where AUTO-07p can be
# installed, the whole-process comparison (benches/vs_auto07p.sh). With BEFORE, a
# checkout of another commit holding the same two benchmarks (e.g. `git worktree add
# /tmp/before COMMIT`), both trees are measured in ROUNDS (default 2) alternating rounds
# and the table shows both with their ratio. Release builds; nothing else should run.
# SKIP_AUTO=1 leaves the AUTO-07p comparison out.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BEFORE=${1:-}
ROUNDS=${2:-2}
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
trees=(after)
[ -n "$BEFORE" ] && trees+=(before)
for who in "${trees[@]}"; do
    dir=$ROOT; [ "$who" = before ] && dir=$BEFORE
    (cd "$dir" && cargo bench --no-run --quiet >/dev/null 2>&1)
done
for round in $(seq "$ROUNDS"); do
    for who in "${trees[@]}"; do
        dir=$ROOT; [ "$who" = before ] && dir=$BEFORE
        echo "round $round: $who" >&2
        (cd "$dir" && cargo bench --quiet --bench critical -- --noplot 2>/dev/null) \
            | awk '/^critical speed\// {sub(/^critical speed\//, ""); name = $0}
                   /time:/ {v = $4; u = $5; if (u == "ms") v *= 1; else if (u == "µs") v /= 1000; else if (u == "s") v *= 1000;
                            print name "\t" v}' >> "$OUT/$who.crit"
        (cd "$dir" && cargo bench --quiet --bench batch 2>/dev/null) \
            | sed -n 's/^wide box, 100 vehicles at the options of \(.*\): .*, \([0-9.]*\) vehicles\/s.*/\1\t\2/p' >> "$OUT/$who.batch"
    done
done
table() { # FILE-SUFFIX HEADER UNIT
    local cols; cols=$(printf ' %s |' "${trees[@]}")
    echo "| $2 |$cols$([ -n "$BEFORE" ] && echo ' after / before |')"
    echo "|---|$(for _ in "${trees[@]}"; do printf -- '---|'; done)$([ -n "$BEFORE" ] && echo '---|')"
    awk -F'\t' -v before="$BEFORE" -v unit="$3" '
        FNR == 1 { f++ }
        { key[$1] = 1; order[$1] = order[$1] ? order[$1] : ++k; s[f, $1] = s[f, $1] " " $2 }
        function median(str,   a, n, i, j, t) { n = split(str, a, " ")
            for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] + 0 < a[i] + 0) { t = a[i]; a[i] = a[j]; a[j] = t }
            return (n % 2) ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2 }
        END { for (name in key) line[order[name]] = name
              for (i = 1; i <= k; i++) { name = line[i]; x = median(s[1, name])
                  if (before != "") { y = median(s[2, name]); printf "| %s | %.4g %s | %.4g %s | %.3f |\n", name, x, unit, y, unit, x / y }
                  else printf "| %s | %.4g %s |\n", name, x, unit } }' \
        "$OUT/after.$1" $([ -n "$BEFORE" ] && echo "$OUT/before.$1")
}
echo "criterion, medians of $ROUNDS rounds (each criterion's own estimate):"
echo
table crit "computation" ms
echo
echo "batch throughput, the 100 wide-box vehicles (seed 12) in one process:"
echo
table batch "options" "vehicles/s"
if [ -z "${SKIP_AUTO:-}" ] && { command -v gfortran >/dev/null 2>&1 && [ -d /usr/lib/auto-07p/lib ] || [ "$(id -u)" = 0 ]; }; then
    echo
    bash "$ROOT/benches/vs_auto07p.sh" 11
fi
