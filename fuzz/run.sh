#!/bin/sh
# Runs one fuzz target for SECONDS (default 600) under nice, from a scratch
# folder, with its corpus in corpus/TARGET and the committed seeds; prints
# the final statistics. Usage: fuzz/run.sh TARGET [SECONDS]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
target=$1
secs=${2:-600}
case $target in
  parse|check|run|compile|fmt|lsp) seeds=rsx ;;
  nexus_wire) seeds=nexus ;;
  hub_frame) seeds=hub ;;
  loaders) seeds=loaders ;;
  *) seeds=$target ;;
esac
mkdir -p "$here/corpus/$target"
scratch=$(mktemp -d)
cd "$scratch"
# A nightly toolchain if there is one, else the stable one told to allow
# the sanitizer flags.
if rustup run nightly rustc --version >/dev/null 2>&1; then
  fuzz="cargo +nightly fuzz"
else
  fuzz="env RUSTC_BOOTSTRAP=1 cargo fuzz"
fi
# No leak checks: the grammar is built once per thread and kept (chumsky's
# recursive rules are a reference cycle, never freed), which LeakSanitizer
# would report at exit (as an empty "crash" file).
export ASAN_OPTIONS=detect_leaks=0
# A target without committed seeds (dap: its bytes are the sequence)
# starts from its corpus alone.
seed_dir="$here/seeds/$seeds"
[ -d "$seed_dir" ] || seed_dir=
nice -n 10 $fuzz run --fuzz-dir "$here" -O "$target" "$here/corpus/$target" ${seed_dir:+"$seed_dir"} -- \
  -max_total_time="$secs" -timeout=20 -rss_limit_mb=4096 -detect_leaks=0 -print_final_stats=1
rm -rf "$scratch"
