#!/usr/bin/env bash
# quadcopter experiment --shard I/N + experiment-merge (CTest: tests/shard.cmake): the merge of
# three shards writes the same summary.json, summary.md and runs.json, byte for byte, as one
# unsharded run of the same list, and the same per-run files; a merge with a shard missing or
# given twice, or of shards flown with other arguments, is refused.
#   tests/shard/test_shard.sh PATH/TO/quadcopter
set -euo pipefail
Q=$(realpath "$1")
tmp=$(mktemp -d /tmp/rcac_shard_test.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
args=(--seeds 2 --alpha 1,0.5 --duration 4)
"$Q" experiment --out whole "${args[@]}" --threads 2 >/dev/null 2>&1
for i in 1 2 3; do
  # Threads differ on purpose: they do not change the flights.
  "$Q" experiment --out part$i "${args[@]}" --threads $((i % 2 + 1)) --shard $i/3 >/dev/null 2>&1
done
[ ! -e part1/summary.json ] || { echo "FAILED: a shard wrote a summary"; exit 1; }
"$Q" experiment-merge part3 part1 part2 --out merged >/dev/null
for f in summary.json summary.md runs.json; do
  cmp whole/$f merged/$f || { echo "FAILED: merged $f differs from the unsharded run's"; exit 1; }
done
diff <(cd whole && ls) <(cd merged && ls) >/dev/null || { echo "FAILED: other files"; exit 1; }
echo "ok: the merge of 3 shards is the unsharded run byte for byte"
if "$Q" experiment-merge part1 part2 --out bad 2>err; then echo "FAILED: merged 2 of 3 shards"; exit 1; fi
grep -q "in no shard given" err || { echo "FAILED: message: $(cat err)"; exit 1; }
if "$Q" experiment-merge part1 part1 part2 part3 --out bad 2>err; then echo "FAILED: shard twice"; exit 1; fi
grep -q "given twice" err || { echo "FAILED: message: $(cat err)"; exit 1; }
"$Q" experiment --out other --seeds 2 --alpha 1,0.5 --duration 5 --shard 2/3 >/dev/null 2>&1
if "$Q" experiment-merge part1 other part3 --out bad 2>err; then echo "FAILED: merged other arguments"; exit 1; fi
grep -q "other arguments" err || { echo "FAILED: message: $(cat err)"; exit 1; }
if "$Q" experiment --out x "${args[@]}" --shard 4/3 2>err; then echo "FAILED: took --shard 4/3"; exit 1; fi
echo "ok: incomplete, doubled and foreign shards refused"
