#!/usr/bin/env bash
# Fails on an #include that crosses the layers' allowed matrix (docs/architecture.md, "Layers"),
# unless .ci/layer_debt.txt lists it as a known crossing still to be moved away; fails too on a
# listed crossing that is gone, so the list can only shrink. Usage: check_layers.sh [ROOT [DEBT]]
set -euo pipefail
root=${1:-"$(cd "$(dirname "$0")/.." && pwd)"}
debt=${2:-"$root/.ci/layer_debt.txt"}

# What each layer may include, besides itself (a layer missing from the tree is skipped).
declare -A allowed=(
  [core]=""
  [render]="core"
  [io]="core"
  [sim]="core"
  [recon]="core"
  [drivers]="core"
  [mocks]="core drivers io"
  [scene]="core io render sim"
  [firmware-host]="core render io sim recon drivers mocks scene"
  [bench]="core render io sim recon drivers mocks scene firmware-host"
  [tests]="core render io sim recon drivers mocks scene firmware-host bench"
)

declare -A listed=()
if [ -f "$debt" ]; then
  while IFS= read -r line; do
    line=${line%%#*}
    line=$(echo "$line" | xargs)
    [ -n "$line" ] && listed["$line"]=0
  done <"$debt"
fi

failures=0
for layer in "${!allowed[@]}"; do
  [ -d "$root/$layer" ] || continue
  # Every quoted include, as "file line path", kept only where it names another layer that
  # this one may not include.
  while read -r file lineno path; do
    target=${path%%/*}
    rel=${file#"$root"/}
    key="$rel -> $path"
    if [ -n "${listed[$key]+x}" ]; then
      listed["$key"]=1
      continue
    fi
    echo "check_layers: $rel:$lineno includes $path, but $layer may include only" \
      "${allowed[$layer]:-nothing} besides itself (docs/architecture.md, Layers)" >&2
    failures=$((failures + 1))
  done < <(grep -rnoE '^#include "[^"]+"' "$root/$layer" --include='*.h' --include='*.cpp' \
    --include='*.hpp' --include='*.cc' |
    sed -E 's/^([^:]+):([0-9]+):#include "([^"]+)"$/\1 \2 \3/' |
    awk -v ok="$layer ${allowed[$layer]}" -v layers="${!allowed[*]}" '
      BEGIN {
        n = split(ok, a, " "); for (i = 1; i <= n; i++) fine[a[i]] = 1
        n = split(layers, b, " "); for (i = 1; i <= n; i++) known[b[i]] = 1
      }
      { t = $3; sub(/\/.*/, "", t); if (t != $3 && (t in known) && !(t in fine)) print }')
done
for key in "${!listed[@]}"; do
  if [ "${listed[$key]}" -eq 0 ]; then
    echo "check_layers: $debt lists '$key', which no longer occurs: take it off the list" >&2
    failures=$((failures + 1))
  fi
done
if [ $failures -gt 0 ]; then
  echo "check_layers: $failures problem(s)" >&2
  exit 1
fi
echo "check_layers: every include within the layers' matrix (${#listed[@]} known crossings listed in $(basename "$debt"))"
