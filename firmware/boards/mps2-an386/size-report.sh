#!/usr/bin/env bash
# Size report and budget gate for the mps2-an386 board image (issue 5).
# Run after `cargo board --locked`, from anywhere. Prints `text_bytes=N data_bytes=N bss_bytes=N`
# and fails if any exceeds its `budget_*` figure in budget.toml next to this script; issue 5's
# goals (`goal_*`) are reported as met or not met, and do not fail the check.
# Usage: size-report.sh [ELF]   (default: the release image from `cargo board`)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
elf="${1:-$here/target/thumbv7em-none-eabihf/release/mps2-an386}"
budget="$here/budget.toml"

[ -f "$elf" ] || { echo "size-report: $elf not found: build it with \`cargo board --locked\`" >&2; exit 1; }
[ -f "$budget" ] || { echo "size-report: $budget not found" >&2; exit 1; }

size_tool=""
for t in llvm-size rust-size arm-none-eabi-size size; do
    if command -v "$t" >/dev/null 2>&1; then size_tool="$t"; break; fi
done
[ -n "$size_tool" ] || { echo "size-report: no size tool (llvm-size, rust-size, arm-none-eabi-size or size) on PATH; install llvm (apt-get install -y llvm) or cargo-binutils" >&2; exit 1; }

# Berkeley format: "text data bss dec hex filename" header, then one line of figures.
read -r text data bss _ < <("$size_tool" "$elf" | awk 'NR == 2 { print $1, $2, $3, $4 }')
for v in "$text" "$data" "$bss"; do
    [[ "$v" =~ ^[0-9]+$ ]] || { echo "size-report: cannot parse the output of $size_tool $elf" >&2; exit 1; }
done

# `KEY = N` (comments after `#`) from budget.toml.
get() {
    local v
    v=$(sed -n "s/^[[:space:]]*$1[[:space:]]*=[[:space:]]*\([0-9][0-9]*\).*/\1/p" "$budget" | head -n 1)
    [ -n "$v" ] || { echo "size-report: $budget has no integer \`$1 = N\`" >&2; exit 1; }
    echo "$v"
}

echo "text_bytes=$text data_bytes=$data bss_bytes=$bss (by $size_tool)"
fail=0
for k in text data bss; do
    v=${!k}
    b=$(get "budget_${k}_bytes")
    if [ "$v" -gt "$b" ]; then
        echo "size-report: ${k}_bytes=$v exceeds the budget $b (budget.toml)" >&2
        fail=1
    else
        echo "  ${k}_bytes=$v <= budget $b"
    fi
done
ram=$((data + bss))
goal() { # name value goal
    if [ "$2" -le "$3" ]; then echo "  goal $1: $2 <= $3 (met)"; else echo "  goal $1: $2 > $3 (NOT MET)"; fi
}
goal text_bytes "$text" "$(get goal_text_bytes)"
goal static_ram_bytes "$ram" "$(get goal_static_ram_bytes)"
exit "$fail"
