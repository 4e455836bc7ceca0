#!/usr/bin/env bash
# CI: two scripts/tune.py workers share one Optuna study in PostgreSQL, as workers on two machines
# would. Starts a throw-away cluster of its own (initdb in a temporary directory, listening only on
# a Unix socket there, on a free port number), runs the two workers at once on one study, checks
# the trial count and that both workers finished trials, and stops the cluster on any exit.
#   scripts/ci_postgres.sh [PROGRAM]     (default build/examples/quadcopter/quadcopter)
# As root (CI) the cluster runs as the `postgres` user (PostgreSQL refuses to run as root).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh tune postgres
PROGRAM=${1:-${BUILD_DIR:-build}/examples/quadcopter/quadcopter}
[ -x "$PROGRAM" ] || { echo "ci_postgres.sh: no quadcopter program at $PROGRAM (scripts/test.sh builds it)" >&2; exit 2; }
PY=${PYTHON:-/usr/bin/python3}
BIN=$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -1)

tmp=$(mktemp -d /tmp/rcac_pg.XXXXXX)
as_db=()
if [ "$(id -u)" -eq 0 ]; then
  chown postgres "$tmp"
  as_db=(runuser -u postgres --)
fi
cleanup() {
  "${as_db[@]}" "$BIN/pg_ctl" -D "$tmp/data" -m immediate stop >/dev/null 2>&1 || true
  rm -rf "$tmp"
}
trap cleanup EXIT

port=$("$PY" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
"${as_db[@]}" "$BIN/initdb" -D "$tmp/data" -U postgres --auth=trust >/dev/null
# Unix socket in the temporary directory only (no TCP listener).
"${as_db[@]}" "$BIN/pg_ctl" -D "$tmp/data" -l "$tmp/log" -w \
  -o "-p $port -k $tmp -c listen_addresses=''" start >/dev/null
"${as_db[@]}" "$BIN/createdb" -h "$tmp" -p "$port" -U postgres tune
url="postgresql://postgres@/tune?host=$tmp&port=$port"
echo "ci_postgres.sh: cluster on $tmp port $port"

trials=6
# Each worker starts 3 trials at most, so both must contribute whichever starts first (these
# flights take milliseconds: without the quota the first worker up could fly all six before the
# other has imported Optuna).
common=(run --program "$PROGRAM" --storage "$url" --trials "$trials" --seeds 1 --alphas 1,0.5
        --duration 8 --startup 3 --no-figures --max-own-trials 3)
"$PY" scripts/tune.py "${common[@]}" --out "$tmp/w0" --worker-index 0 > "$tmp/w0.log" 2>&1 &
w0=$!
"$PY" scripts/tune.py "${common[@]}" --out "$tmp/w1" --worker-index 1 > "$tmp/w1.log" 2>&1 &
w1=$!
rc=0
wait "$w0" || rc=$?
wait "$w1" || rc=$?
cat "$tmp/w0.log" "$tmp/w1.log"
[ "$rc" -eq 0 ] || { echo "ci_postgres.sh: a worker failed" >&2; exit 1; }

"$PY" - "$url" "$trials" <<'PYEOF'
import sys
import optuna
url, trials = sys.argv[1], int(sys.argv[2])
study = optuna.load_study(study_name="rcac", storage=url)
done = study.get_trials(states=(optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED))
workers = {t.user_attrs["worker"].split(":")[-1] for t in done}
left = study.get_trials(states=(optuna.trial.TrialState.RUNNING, optuna.trial.TrialState.WAITING))
print("ci_postgres.sh: %d finished trials, workers %s" % (len(done), sorted(workers)))
# Each worker stops once the study has `trials` finished; the other may be inside one more.
ok = trials <= len(done) <= trials + 1 and workers == {"0", "1"} and not left
sys.exit(0 if ok else 1)
PYEOF
echo "ci_postgres.sh: ok"
