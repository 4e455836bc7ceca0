#!/usr/bin/env bash
# The fault table of docs/robustness.md (scripts/robustness.sh faults).
#   scripts/faults.sh [OUT_DIR]      default OUT_DIR: build/robustness
exec "$(dirname "$0")/robustness.sh" faults "$@"
