#!/usr/bin/env bash
# The API reference from the headers' doc comments (Doxygen, docs/Doxyfile): build-docs/html/index.html.
# Doxygen warnings in include/rcac/core are errors (a second pass over the core alone with
# WARN_AS_ERROR); those elsewhere are printed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh docs
OUT=${BUILD_DIR:-build-docs}
mkdir -p "$OUT"
( cat docs/Doxyfile; echo "OUTPUT_DIRECTORY = $OUT" ) | doxygen -
( cat docs/Doxyfile
  echo "OUTPUT_DIRECTORY = $OUT/core-check"
  echo "INPUT = include/rcac/core"
  echo "USE_MDFILE_AS_MAINPAGE ="
  echo "WARN_AS_ERROR = FAIL_ON_WARNINGS" ) | doxygen -
echo "docs.sh: $OUT/html/index.html"
