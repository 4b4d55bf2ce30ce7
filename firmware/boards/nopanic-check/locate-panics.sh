#!/usr/bin/env bash
# Lists the panic paths that make `cargo nopanic` fail: builds the check with a defined panic
# handler (feature `locate-panics`), then prints, for every call into the panic machinery, the
# inlined call stack at that site (innermost first). Needs llvm-objdump and llvm-symbolizer
# (Debian's `llvm` package). Extra arguments go to cargo, e.g. `--features deliberate-panic`.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
target_dir="${CARGO_TARGET_DIR:-$here/target}"
cargo build --release --manifest-path "$here/Cargo.toml" --target thumbv7em-none-eabihf \
    --features locate-panics "$@"
elf="$target_dir/thumbv7em-none-eabihf/release/nopanic-check"
# Calls into core's panic entry points (`core::panicking::*`, `*_fail`) and the handler, from
# outside them.
llvm-objdump -d --demangle --no-show-raw-insn "$elf" |
    awk '/^[0-9a-f]+ </ { fn = $0; next }
         /\tb(l|\.w|lx)?\t0x[0-9a-f]+ <(core::[^>]*(panic|_fail)|__rustc::rust_begin_unwind)/ {
             if (fn !~ /<(core::[^>]*(panic|_fail)|__rustc::rust_begin_unwind)/) {
                 sub(":", "", $1); c = $0; sub(/^[^<]*</, "", c); sub(/>.*$/, "", c); print $1, c
             }
         }' |
    while read -r addr callee; do
        echo "=== 0x$addr calls ${callee}"
        llvm-symbolizer --obj="$elf" --inlining --demangle "0x$addr" |
            paste -d ' ' - - | sed -E 's/::h[0-9a-f]{16}//; s#/[^ ]*/(src|registry/src/[^/]*)/#\1/#' |
            head -12
    done
