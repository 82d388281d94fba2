#!/usr/bin/env bash
# scripts/check_layers.sh passes on the repository, and on a planted back edge fails naming the
# file, line and include; a crossing in the debt list passes, and a stale debt line fails.
set -euo pipefail
src=${1:?usage: check_layers_test.sh SOURCE_DIR}
check="$src/scripts/check_layers.sh"
fail() { echo "FAIL: $*" >&2; exit 1; }

bash "$check" "$src" >/dev/null || fail "the repository crosses its layers (run scripts/check_layers.sh)"

t=$(mktemp -d)
trap 'rm -rf "$t"' EXIT
mkdir -p "$t/core" "$t/render" "$t/io" "$t/bench" "$t/tests/support"
printf '#pragma once\n' >"$t/core/grid.h"
printf '#pragma once\n#include "core/grid.h"\n#include <vector>\n#include "local.h"\n' >"$t/render/volume.h"
printf '#pragma once\n#include "core/grid.h"\n' >"$t/io/reader.h"
printf '#include "render/volume.h"\n#include "io/reader.h"\n' >"$t/tests/support/x.h"
: >"$t/debt.txt"
bash "$check" "$t" "$t/debt.txt" >/dev/null || fail "a tree within the matrix failed"

# The back edge: io includes render.
printf '#pragma once\n#include "core/grid.h"\n\n#include "render/volume.h"\n' >"$t/io/reader.h"
if out=$(bash "$check" "$t" "$t/debt.txt" 2>&1); then fail "a planted back edge passed"; fi
echo "$out" | grep -q 'io/reader.h:4 includes render/volume.h' || fail "the message does not name it: $out"
# bench may not include tests.
printf '#include "tests/support/x.h"\n' >"$t/bench/b.cpp"
if bash "$check" "$t" "$t/debt.txt" >/dev/null 2>&1; then fail "bench including tests passed"; fi

# Listed as debt, both pass; a listed crossing that is gone fails.
printf 'io/reader.h -> render/volume.h  # to move\nbench/b.cpp -> tests/support/x.h\n' >"$t/debt.txt"
bash "$check" "$t" "$t/debt.txt" >/dev/null || fail "crossings listed as debt failed"
printf '#pragma once\n#include "core/grid.h"\n' >"$t/io/reader.h"
if out=$(bash "$check" "$t" "$t/debt.txt" 2>&1); then fail "a stale debt line passed"; fi
echo "$out" | grep -q "no longer occurs" || fail "the message does not say the line is stale: $out"
echo "check_layers: all cases behave"
