#!/bin/sh
# Runs one fuzz target (docs/fuzzing.md): fuzz/run.sh TARGET [SECONDS] [LIBFUZZER_ARGS...]
# TARGET is scene, pipeline or control; SECONDS defaults to 600. The corpus grows in
# fuzz/corpus/TARGET and crashes land in fuzz/artifacts/TARGET (both ignored by git).
set -eu
target=$1
seconds=${2:-600}
[ $# -ge 2 ] && shift 2 || shift $#
cd "$(dirname "$0")/.."
mkdir -p "fuzz/corpus/$target"
case $target in
    scene) cp scenes/*.toml "fuzz/corpus/scene/"; set -- -dict=fuzz/scene.dict "$@" ;;
    pipeline) set -- -max_len=512 "$@" ;;
esac
# no sanitizer: the workspace forbids `unsafe`, so AddressSanitizer adds little but time
exec cargo +nightly fuzz run --sanitizer none "$target" -- -max_total_time="$seconds" -timeout=10 "$@"
