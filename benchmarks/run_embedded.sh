#!/usr/bin/env bash
# benchmarks/run_embedded.sh OUTDIR → OUTDIR/embedded.json and OUTDIR/embedded.md (see embedded/run_embedded.sh).
exec "$(dirname "$0")/embedded/run_embedded.sh" "$@"
