#!/bin/sh
# The testbed's xdot beside CasADi's C of the same expression DAG, in one C harness
# (README.md). Needs python3 with casadi (pip install casadi) and a C compiler; not run by CI.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
out=${OUT:-${TMPDIR:-/tmp}/fathom-casadi-anchor}
CC=${CC:-gcc}
mkdir -p "$out"
python3 "$here/export.py" "${GOLDEN:-$root/codegen/tests/golden/testbed_auv_baked.rs}" "$out"
cargo build --release --quiet --manifest-path "$here/fathomlib/Cargo.toml" --target-dir "$out/target"
$CC -O3 -march=native -c "$out/cas_model.c" -o "$out/cas_model.o"
$CC -O3 -march=native -I"$out" "$here/harness.c" "$out/cas_model.o" \
  "$out/target/release/libfathomlib.a" -lm -lpthread -ldl -o "$out/harness"
"$out/harness"
