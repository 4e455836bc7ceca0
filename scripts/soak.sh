#!/usr/bin/env bash
# The one-hour soak of docs/robustness.md (scripts/robustness.sh soak).
#   scripts/soak.sh [OUT_DIR] [--duration S]      default OUT_DIR: build/robustness
exec "$(dirname "$0")/robustness.sh" soak "$@"
