#!/usr/bin/env bash
# The API reference from the headers' doc comments (Doxygen, docs/Doxyfile): build-docs/html/index.html.
# Two passes. The first, the published reference, lists everything (EXTRACT_ALL = YES) and prints its
# warnings. The second, over include/rcac/core alone, fails on any warning; with EXTRACT_ALL = NO and
# WARN_IF_UNDOCUMENTED = YES an undocumented public class, enum, typedef, function or data member of
# the core warns (the detail and simd namespaces are excluded in docs/Doxyfile); Doxygen does not warn
# about an undocumented enumerator, so scripts/doc_enumerators.py checks those in the pass's XML.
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
  echo "EXTRACT_ALL = NO"
  echo "WARN_IF_UNDOCUMENTED = YES"
  echo "GENERATE_XML = YES"
  echo "WARN_AS_ERROR = FAIL_ON_WARNINGS" ) | doxygen -
scripts/doc_enumerators.py "$OUT/core-check/xml"
echo "docs.sh: $OUT/html/index.html"
