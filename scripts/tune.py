#!/usr/bin/python3
"""Searches RCAC hyperparameters of the adaptive autopilot on the reference plant with Optuna.

Each trial writes one hyperparameter file (the program's --rcac-config JSON, docs/tuning.md) and
flies the `quadcopter` program with it over every (alpha, seed) of the search set, reading each
flight's --summary. By default a flight is docs/results.md's experiment flight on the default
signal path: the mission, then a hover up to 400 s, gyro noise 0.05 rad/s, the conditions in which
the pitch-rate gains of the paper's set drift until the rate loop oscillates. `quadcopter fly` and
`quadcopter experiment` fly through one flight runner, so a trial's flight is, number for number,
the run of `quadcopter experiment --rcac-config FILE` at the same seed and alpha whose
configuration names the file's pitch-rate deadzone (`adaptive` for none, `adaptive-n1` ... `-n3`). Objective
(minimised): the mean over those flights of

    J_r + w * J_omega  (+ penalties: oscillation, hover drift growth, a failed flight or crash)

with an intermediate report after every flight, so that Optuna's pruner stops clearly bad trials
early. The study lives in one storage (default a SQLite file in --out): running the same command
again continues it up to --trials finished trials; trials left RUNNING by a killed worker are
found by their stale heartbeat, marked FAIL and their parameters re-enqueued once, so no finished
trial is lost and none is flown twice. --storage postgresql://... lets workers on many machines
share one study; --workers N starts N local worker processes.

Subcommands:
  run     (default) run or continue the study, then write best.json, best.px4.params, report.md
  export  write best.json / best.px4.params / report.md / figures of the study as it stands
  score   fly one hyperparameter file over the search set and print its objective (the score a
          trial with that file recorded)

Uses Debian's python3 (python3-optuna, python3-cmaes, python3-matplotlib; scripts/deps.sh tune).
"""

import argparse
import atexit
import contextlib
import copy
import fcntl
import json
import logging
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

STUDY = "rcac"              # fixed study name: the same command resumes the same study
HEARTBEAT_S = 2             # a RUNNING trial whose worker stopped beating for GRACE_S is stale
GRACE_S = 6
FAILED_PENALTY = 10.0       # objective of a flight that diverged or stayed far off its path
DEFAULT_PROGRAM = os.path.join(ROOT, "build", "examples", "quadcopter", "quadcopter")
SCRATCH_PREFIX = "rcac-tune-"   # per-process temporary folder: rcac-tune-<pid>-XXXXXX


# --------------------------------------------------------------------------------------------
# Stopping on SIGINT / SIGTERM, and temporary files

class Interrupted(Exception):
    """Raised in a process that received SIGINT (Ctrl-C) or SIGTERM, at the next point where it
    can stop: inside a flight (the flight's process is killed), or between flights and trials."""


# signal: the stop signal received (None: none yet); in_flight: a flight's subprocess is running,
# so the handler may raise at once (subprocess.run kills its child on the way out).
STOP = {"signal": None, "in_flight": False}


def on_stop_signal(signum, frame):
    first = STOP["signal"] is None
    STOP["signal"] = signum
    if first and STOP["in_flight"]:
        raise Interrupted()


def check_stop():
    if STOP["signal"] is not None:
        raise Interrupted()


class QuietStop(logging.Filter):
    """Drops Optuna's "Trial N failed ..." warnings (one with a traceback) for the trial that a
    stop signal ended: the worker prints its own line instead."""

    def filter(self, record):
        return not (STOP["signal"] is not None and "failed with" in record.getMessage())


_scratch = []


def scratch_dir():
    """This process's temporary folder, made on first use and removed at exit. Folders of
    processes that no longer exist (a worker killed by SIGKILL cannot clean up) are removed
    first, so the next run on this machine sweeps them; a parent removes its workers' at once."""
    if not _scratch:
        root = tempfile.gettempdir()
        for name in os.listdir(root):
            pid = name[len(SCRATCH_PREFIX):].split("-")[0]
            if name.startswith(SCRATCH_PREFIX) and pid.isdigit() and not pid_alive(int(pid)):
                shutil.rmtree(os.path.join(root, name), ignore_errors=True)
        _scratch.append(tempfile.mkdtemp(prefix="%s%d-" % (SCRATCH_PREFIX, os.getpid())))
        atexit.register(shutil.rmtree, _scratch[0], True)
    return _scratch[0]


def remove_scratch_of(pid):
    root = tempfile.gettempdir()
    for name in os.listdir(root):
        if name.startswith("%s%d-" % (SCRATCH_PREFIX, pid)):
            shutil.rmtree(os.path.join(root, name), ignore_errors=True)


def pid_alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:   # another user's process
        return True
    return True


def write_atomic(path, write):
    """Writes a file through write(temporary path), then renames it into place: a reader (or a
    second writer) sees the old file or the new one, never a half-written one."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text_atomic(path, text):
    def write(tmp):
        with open(tmp, "w") as f:
            f.write(text)
    write_atomic(path, write)


# --------------------------------------------------------------------------------------------
# The search space and the hyperparameter file of a trial

AXES = {"position": ("x", "y", "z"), "velocity": ("x", "y", "z"),
        "attitude": ("roll", "pitch", "yaw"), "rate": ("roll", "pitch", "yaw")}


class Target:
    """One field of the hyperparameter file a search parameter sets, by its schema path
    (`quadcopter schema`): the entry `index` of an array field (None: the field itself), set to the
    parameter's value times `scale`."""

    def __init__(self, path, index=None, scale=1.0):
        self.path, self.index, self.scale = path, index, scale


class Param:
    """One search parameter: its Optuna name (kept from earlier studies, so that they resume), a
    float range [low, high] (log: searched on a log scale) or the categorical `choices`, and the
    fields it sets. The ranges are tuning choices; check_space() verifies that they lie within the
    schema's bounds of every field they set."""

    def __init__(self, name, targets, low=None, high=None, log=False, choices=None):
        self.name, self.targets = name, targets
        self.low, self.high, self.log, self.choices = low, high, log, choices


# The smallest pitch-rate deadzone width the width rule allows on the reference vehicle, rad/s
# (the program's default fixed width, `quadcopter fly --help` --dz-s; docs/results.md).
DEADZONE_RULE_WIDTH = 0.15


def search_space(space):
    """The parameters of a trial, in the order they are suggested: the rate loop (every axis alike,
    as the PX4 set keeps them) and the pitch-rate deadzone; with space 'all' also P0 and R_u of the
    three outer loops."""
    rate = ["rate.%s.updater." % axis for axis in AXES["rate"]]
    dz = "rate.pitch.deadzone."
    params = [
        Param("rate.p0", [Target(u + "p0") for u in rate], 1e-5, 1.0, log=True),
        Param("rate.ru", [Target(u + "ru") for u in rate], 1e-3, 10.0, log=True),
        # The flown filter is (0, N): the search sets its last tap.
        Param("rate.n", [Target(u + "filter", -1) for u in rate], -100.0, -0.5),
        Param("pitch.deadzone", [Target(dz + "kind")], choices=["none", "n1", "n2", "n3"]),
        # From the width rule's width (DEADZONE_RULE_WIDTH, docs/results.md "The deadzone width":
        # narrower, N1 and N3 oscillate in some of the map's conditions the search does not fly,
        # gusts among them) to 0.5 rad/s. One width for every kind (s of N1, s1 of N2 and N3);
        # N3's end s2 = 2.5 s1 and N2's a as in the paper's figures (s1 = 0.02 -> s2 = 0.05), so
        # the kinds are compared at equal widths.
        Param("pitch.dz_s1", [Target(dz + "n1.s"), Target(dz + "n2.s1"), Target(dz + "n3.s1"),
                              Target(dz + "n3.s2", scale=2.5)], DEADZONE_RULE_WIDTH, 0.5, log=True),
    ]
    if space == "all":
        for loop in ("position", "velocity", "attitude"):
            updaters = ["%s.%s.updater." % (loop, axis) for axis in AXES[loop]]
            params.append(Param(loop + ".p0", [Target(u + "p0") for u in updaters], 1e-4, 10.0, log=True))
            params.append(Param(loop + ".ru", [Target(u + "ru") for u in updaters], 1e-4, 1.0, log=True))
    return params


def program_schema(args):
    """The program's schema of the hyperparameter file: path -> field (`quadcopter schema`)."""
    r = subprocess.run([program_path(args), "schema"], stdout=subprocess.PIPE, check=True, text=True)
    return {f["path"]: f for f in json.loads(r.stdout)["fields"]}


def within(x, field):
    """x lies within the field's bounds (min/max null: unbounded on that side)."""
    lo, hi = field.get("min"), field.get("max")
    if lo is not None and (x <= lo if field["min_open"] else x < lo):
        return False
    if hi is not None and (x >= hi if field["max_open"] else x > hi):
        return False
    return True


def space_errors(schema, params):
    """What is wrong with the search space against the schema: a path it does not have, a field of
    another type, a choice it does not accept, a range end outside the field's bounds ([] if
    nothing)."""
    errors = []
    for p in params:
        for t in p.targets:
            f = schema.get(t.path)
            if f is None:
                errors.append("%s: %s is not a field of the hyperparameter file" % (p.name, t.path))
                continue
            if p.choices is not None:
                if f["type"] != "enum":
                    errors.append("%s: %s is a %s, not a choice" % (p.name, t.path, f["type"]))
                else:
                    errors += ["%s: %s does not take %r (%s)" % (p.name, t.path, c, ", ".join(f["values"]))
                               for c in p.choices if c not in f["values"]]
                continue
            if f["type"] not in ("number", "vector", "matrix") or (t.index is not None) != (f["type"] == "vector"):
                errors.append("%s: %s is a %s" % (p.name, t.path, f["type"]))
                continue
            for end in (p.low, p.high):
                x = end * t.scale
                # A matrix field set by a number p is P = p I: p must be > 0 for it to be definite.
                if not within(x, f) or (f["type"] == "matrix" and not x > 0):
                    errors.append("%s: %s = %r is outside its bounds (%s)" % (p.name, t.path, x, f.get("bounds_message")))
    return errors


def check_space(args, space):
    errors = space_errors(program_schema(args), search_space(space))
    if errors:
        sys.exit("tune.py: the search space does not fit the program's hyperparameter file:\n  " +
                 "\n  ".join(errors))


def suggest(trial, space):
    """The parameters of one trial (search_space), by their Optuna names."""
    p = {}
    for q in search_space(space):
        if q.choices is not None:
            p[q.name] = trial.suggest_categorical(q.name, q.choices)
        else:
            p[q.name] = trial.suggest_float(q.name, q.low, q.high, log=q.log)
    return p


def config_for(base, p, space="all"):
    """The hyperparameter document of parameters p, on top of the program's defaults `base`: each
    parameter of p sets the fields of its targets."""
    doc = copy.deepcopy(base)
    for q in search_space(space):
        if q.name not in p:
            continue
        for t in q.targets:
            keys = t.path.split(".")
            parent = doc
            for k in keys[:-1]:
                parent = parent[k]
            value = p[q.name] if q.choices is not None else p[q.name] * t.scale  # x * 1.0 is x
            if t.index is None:
                parent[keys[-1]] = value
            else:
                parent[keys[-1]][t.index] = value
    return doc


def config_text(doc):
    """The document as the program writes it (json.dumps with 2 spaces keeps the key order)."""
    return json.dumps(doc, indent=2) + "\n"


# --------------------------------------------------------------------------------------------
# Flights

def program_path(args):
    q = args.program or DEFAULT_PROGRAM
    if not os.path.exists(q):
        sys.exit("tune.py: the quadcopter program is not at %s (build it: scripts/run.sh, or "
                 "give --program)" % q)
    return q


def flight_set(args):
    """The (alpha, seed) pairs of the search, in the fixed order of the intermediate reports."""
    return [(a, s) for s in args.seeds for a in args.alphas]


def flight_command(args, config_file, alpha, seed):
    # --allow-incomplete: a flight that does not complete is scored (flight_score), not an error.
    cmd = [program_path(args), "--rcac-config", config_file, "--summary", "-", "-q",
           "--allow-incomplete", "--seed", str(seed), "--alpha", repr(alpha),
           "--gyro-noise", repr(args.gyro_noise)]
    if args.duration > 0:
        cmd += ["--duration", repr(args.duration)]
    if args.float:
        cmd.append("--float")
    return cmd + list(args.flight_args)


def fly(args, config_file, alpha, seed):
    cmd = flight_command(args, config_file, alpha, seed)
    check_stop()
    STOP["in_flight"] = True
    try:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    finally:
        STOP["in_flight"] = False
    # Ctrl-C reaches the flight too (one process group): a flight killed by it is a stop, not an error.
    check_stop()
    if r.returncode != 0:
        raise RuntimeError("%s: %s" % (" ".join(cmd), r.stderr.strip()))
    return json.loads(r.stdout)


def oscillation_penalty(summary, args):
    """Penalty for a sustained oscillation: the `oscillation` object of the summary when the
    program writes one (its `detected` flag or `amplitude`), else none."""
    osc = summary.get("oscillation")
    if not isinstance(osc, dict):
        return 0.0
    if osc.get("detected") is True:
        return args.oscillation_penalty
    return 0.0


def flight_failed(summary, args):
    """True for a flight that crashed or lost its path: a non-finite command, a touchdown away
    from the mission's landing (a crash: the vehicle fell to the ground), more than
    --max-position-error off the path, or a flight at least as long as the mission that did not
    complete it (the program's status "failed"). A flight shorter than the mission (--duration
    below it) cannot complete it and is judged by the rest only."""
    if (summary.get("non_finite_commands", 0) > 0 or summary.get("unplanned_touchdowns", 0) > 0
            or summary.get("max_position_error_m", 0.0) > args.max_position_error
            or summary.get("status") == "failed"):
        return True
    whole = not (summary.get("duration_s", 0.0) < summary.get("mission_duration_s", 0.0))
    return whole and not summary.get("completed", False)


def flight_score(summary, args):
    """(score, failed): J_r + w J_omega plus the penalties of one flight."""
    jr, jw = summary.get("J_r"), summary.get("J_omega")
    if jr is None or jw is None or not (math.isfinite(jr) and math.isfinite(jw)):
        return FAILED_PENALTY, True
    failed = flight_failed(summary, args)
    if failed:
        return FAILED_PENALTY, True
    s = jr + args.w_omega * jw
    s += args.drift_weight * max(0.0, abs(summary.get("pitch_gain_growth", 0.0)) - args.drift_allowance)
    s += oscillation_penalty(summary, args)
    return s, False


def evaluate(args, doc, report=None):
    """Flies doc over the search set. report(step, running mean) may raise to stop early.
    Returns (objective, flights) with one record per flight."""
    fd, path = tempfile.mkstemp(prefix="rcac-trial-", suffix=".json", dir=scratch_dir())
    flights = []
    try:
        with os.fdopen(fd, "w") as f:
            f.write(config_text(doc))
        total = 0.0
        for step, (alpha, seed) in enumerate(flight_set(args)):
            s = fly(args, path, alpha, seed)
            score, failed = flight_score(s, args)
            total += score
            flights.append({"alpha": alpha, "seed": seed, "J_r": s.get("J_r"),
                            "J_omega": s.get("J_omega"), "score": score, "failed": failed,
                            "pitch_gain_growth": s.get("pitch_gain_growth"),
                            "oscillation": s.get("oscillation"),
                            "unplanned_touchdowns": s.get("unplanned_touchdowns"),
                            "status": s.get("status")})
            if report is not None:
                report(step, total / (step + 1), failed, flights)
        return total / len(flights), flights
    finally:
        os.unlink(path)


# --------------------------------------------------------------------------------------------
# The study

def load_optuna():
    try:
        import optuna
    except ImportError:
        sys.exit("tune.py: needs Optuna (scripts/deps.sh tune; run with Debian's /usr/bin/python3)")
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    logging.getLogger("optuna.study._optimize").addFilter(QuietStop())
    # Heartbeats, stale-trial retry and the CMA-ES fallback are marked experimental in Optuna 3.1.
    import warnings
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


def storage_url(args):
    if args.storage:
        return args.storage
    return "sqlite:///" + os.path.abspath(os.path.join(args.out, "study.db"))


def storage_text(args):
    """The storage as the results name it: the default SQLite file by --out as given."""
    return args.storage or "sqlite:///" + os.path.join(args.out, "study.db")


class TrialClaim:
    """Serialises, among the local workers of one SQLite study, the two moments at which a worker
    claims a trial: taking a WAITING trial (a re-queued one) and failing a stale RUNNING one.
    Optuna does both as read-check-write; its row lock (SELECT ... FOR UPDATE) is a no-op in
    SQLite, so two workers could both take the same waiting trial (both fly it, then one fails to
    record it: "Trial#N has already finished", a UNIQUE constraint on its parameters) or both
    fail one stale trial and re-enqueue it twice. An exclusive lock on a file beside the database
    makes each claim atomic; server databases (PostgreSQL) lock the row themselves and get none."""

    def __init__(self, args):
        url = storage_url(args)
        self.path = None
        if url.startswith("sqlite:///"):
            self.path = url[len("sqlite:///"):] + ".lock"
        self.fd = None

    def acquire(self):
        if self.path is not None and self.fd is None:
            self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            fcntl.flock(self.fd, fcntl.LOCK_EX)

    def release(self):
        if self.fd is not None:
            fcntl.flock(self.fd, fcntl.LOCK_UN)
            os.close(self.fd)
            self.fd = None

    @contextlib.contextmanager
    def held(self):
        self.acquire()
        try:
            yield
        finally:
            self.release()


def make_storage(optuna, args):
    kwargs = {}
    url = storage_url(args)
    if url.startswith("sqlite"):
        kwargs = {"connect_args": {"timeout": 60}}   # several local workers share the file
    # Workers starting together on a new database race to create its tables (the loser gets an
    # integrity error from the database): the loser tries again and finds them.
    import sqlalchemy.exc
    for attempt in range(10):
        try:
            return optuna.storages.RDBStorage(
                url, engine_kwargs=kwargs, heartbeat_interval=HEARTBEAT_S, grace_period=GRACE_S,
                failed_trial_callback=optuna.storages.RetryFailedTrialCallback(max_retry=3))
        except (sqlalchemy.exc.IntegrityError, sqlalchemy.exc.ProgrammingError,
                sqlalchemy.exc.OperationalError):
            if attempt == 9:
                raise
            time.sleep(0.5 + 0.3 * attempt)


def make_sampler(optuna, args, worker, done=0):
    # Distinct streams per worker, and per restart (`done`: trials the study held when this worker
    # opened it), so that a resumed study does not draw its first random trials again; a fresh
    # study with one worker is reproducible from --seed.
    seed = args.seed + 1000 * worker + 1000003 * done
    if args.sampler == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False,
                                            n_startup_trials=args.startup)
    if args.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=args.startup)


def open_study(optuna, args, worker=0):
    pruner = optuna.pruners.MedianPruner(n_startup_trials=args.startup, n_warmup_steps=1)
    storage = make_storage(optuna, args)
    done = 0
    try:
        done = len(optuna.load_study(study_name=STUDY, storage=storage).get_trials(deepcopy=False))
    except KeyError:  # no such study yet
        pass
    study = optuna.create_study(study_name=STUDY, storage=storage,
                                sampler=make_sampler(optuna, args, worker, done), pruner=pruner,
                                direction="minimize", load_if_exists=True)
    settings = study_settings(args)
    stored = study.user_attrs.get("settings")
    if stored is None:
        study.set_user_attr("settings", settings)
    elif stored != settings:
        sys.exit("tune.py: the study in %s was made with other settings:\n  stored %s\n  given  %s\n"
                 "(use another --out/--storage, or the same flags)" %
                 (storage_url(args), json.dumps(stored), json.dumps(settings)))
    return study


def study_settings(args):
    """What defines the objective: a resumed study must keep it."""
    return {"space": args.space, "alphas": args.alphas, "seeds": args.seeds,
            "duration": args.duration, "gyro_noise": args.gyro_noise, "float": args.float, "w_omega": args.w_omega,
            "drift_weight": args.drift_weight, "drift_allowance": args.drift_allowance,
            "oscillation_penalty": args.oscillation_penalty,
            "max_position_error": args.max_position_error, "flight_args": list(args.flight_args)}


def finished(optuna, study):
    states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
    return study.get_trials(deepcopy=False, states=states)


def base_config(args):
    r = subprocess.run([program_path(args), "--write-rcac-config", "-"], stdout=subprocess.PIPE,
                       check=True, text=True)
    return json.loads(r.stdout)


def progress(optuna, label):
    def callback(study, trial):
        try:
            best = study.best_trial
            best_text = "best %.6g (trial %d)" % (best.value, best.number)
        except ValueError:
            best_text = "no complete trial yet"
        value = "-" if trial.value is None else "%.6g" % trial.value
        n = len(finished(optuna, study))
        print("%strial %d %s %s | %d finished | %s" % (label, trial.number, trial.state.name.lower(),
                                                       value, n, best_text), flush=True)
    return callback


def work(args, worker):
    """One worker: runs trials until the study has --trials finished ones, then, before leaving,
    waits for trials still RUNNING elsewhere (a killed worker's go stale and are re-enqueued) and
    runs what is waiting, so that a study a worker leaves is complete."""
    optuna = load_optuna()
    study = open_study(optuna, args, worker)
    check_space(args, args.space)
    base = base_config(args)

    current = []   # the trial being flown, for the message and re-queue after a stop
    claim = TrialClaim(args)

    def objective(trial):
        claim.release()   # the trial is ours (RUNNING): the next worker may claim one
        current[:] = [trial]
        p = suggest(trial, args.space)
        doc = config_for(base, p)
        trial.set_user_attr("rcac_config", config_text(doc))
        trial.set_user_attr("worker", "%s:%d:%d" % (socket.gethostname(), os.getpid(), worker))

        def report(step, value, failed, flights):
            check_stop()
            trial.report(value, step)
            if failed or trial.should_prune():
                trial.set_user_attr("flights", flights)
                raise optuna.TrialPruned()

        value, flights = evaluate(args, doc, report)
        trial.set_user_attr("flights", flights)
        return value

    label = "[worker %d] " % worker
    callbacks = [progress(optuna, label)]
    W = optuna.trial.TrialState.WAITING
    R = optuna.trial.TrialState.RUNNING
    # One trial at a time, started only while finished + running trials fall short of --trials:
    # a trial RUNNING elsewhere counts, since it finishes or, if its worker died, goes stale and is
    # re-enqueued (WAITING) with its parameters, and that retry takes its place in the count.
    # With --max-own-trials N this worker starts N trials at most and then leaves the rest to the
    # others (a per-worker budget, e.g. one task of a job array with a time limit).
    own = 0
    while True:
        if args.max_own_trials > 0 and own >= args.max_own_trials:
            return study
        check_stop()
        # The claim is held from the count to the trial's start (objective() releases it), so
        # that a waiting trial this worker counts is the one it takes.
        claim.acquire()
        try:
            optuna.storages.fail_stale_trials(study)
            running = study.get_trials(deepcopy=False, states=(R,))
            start = (study.get_trials(deepcopy=False, states=(W,))
                     or len(finished(optuna, study)) + len(running) < args.trials)
            if start:
                study.optimize(objective, callbacks=callbacks, n_trials=1)
                own += 1
        except Interrupted:
            # Optuna marked the trial FAIL; its parameters wait for the next run, which flies
            # them first (as a killed worker's trial is retried).
            if current and current[0].params:
                study.enqueue_trial(current[0].params,
                                    user_attrs={"interrupted_trial": current[0].number})
            if args.spawned:
                print("%sinterrupted in trial %d (its parameters re-queued)" %
                      (label, current[0].number) if current else label + "interrupted",
                      flush=True)
            raise
        finally:
            claim.release()
        if start:
            continue
        if not running:
            return study
        for _ in range(10 * HEARTBEAT_S):
            check_stop()
            time.sleep(0.1)


def count_line(optuna, study, args):
    """(line, finished): how many trials the study has finished of the --trials asked, and how
    many are left RUNNING (a killed worker's, retried by the next run once their heartbeat is
    stale)."""
    n = len(finished(optuna, study))
    running = len(study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)))
    line = "%d of %d trials finished" % (n, args.trials)
    if running:
        line += ", %d left running" % running
    return line, n


def describe_exit(rc):
    if rc < 0:
        try:
            return "killed by " + signal.Signals(-rc).name
        except ValueError:
            return "killed by signal %d" % -rc
    return "exit status %d" % rc


def run(args):
    """Runs the study (this process as the one worker, or --workers N worker processes), then
    prints how many trials finished and, only in this process and only when the study is
    complete, writes the results. Exit status: 0 with the study complete (or, with
    --max-own-trials, this worker's budget spent), 1 when a worker failed or died by a signal or
    the study fell short of --trials, 128 + signal number after SIGINT / SIGTERM."""
    os.makedirs(args.out, exist_ok=True)
    optuna = load_optuna()
    if args.workers <= 1:
        study = work(args, args.worker_index)
        line, n = count_line(optuna, study, args)
        if args.spawned:
            return
        print("tune.py: " + line, flush=True)
        if n < args.trials:
            if args.max_own_trials > 0:   # this worker's share is done; others carry on
                return
            sys.exit(1)
    else:
        # N local workers: this script again, one process each (each one its own sampler seed).
        # They only fly; this process reports and exports, once. The study is opened here first:
        # a settings mismatch is reported once, and the workers find its tables made.
        open_study(optuna, args)
        base = ([sys.executable, os.path.abspath(__file__), "run"] + strip_workers(sys.argv[1:])
                + ["--no-export", "--spawned"])
        procs = [subprocess.Popen(base + ["--workers", "1", "--worker-index", str(i)])
                 for i in range(args.workers)]
        forwarded = False
        while any(p.poll() is None for p in procs):
            if STOP["signal"] is not None and not forwarded:
                # Ctrl-C in a terminal reaches the workers too; a signal sent to this process
                # alone is passed on, so that they stop at their next flight.
                for p in procs:
                    if p.poll() is None:
                        p.send_signal(STOP["signal"])
                forwarded = True
            time.sleep(0.2)
        for p in procs:   # a killed worker could not remove its temporary folder
            remove_scratch_of(p.pid)
        check_stop()
        study = open_study(optuna, args)
        line, n = count_line(optuna, study, args)
        bad = ["worker %d %s" % (i, describe_exit(p.returncode))
               for i, p in enumerate(procs) if p.returncode != 0]
        if bad or n < args.trials:
            sys.exit("tune.py: %s%s; rerun the same command to continue the study" %
                     (line, "".join("; " + b for b in bad)))
        print("tune.py: " + line, flush=True)
    if not args.no_export:
        export(args, study)


def strip_workers(argv):
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
            continue
        if a in ("run",):
            continue
        if a in ("--workers", "--worker-index"):
            skip = True
            continue
        if a.startswith("--workers=") or a.startswith("--worker-index="):
            continue
        out.append(a)
    return out


# --------------------------------------------------------------------------------------------
# Results

def export(args, study=None):
    optuna = load_optuna()
    if study is None:
        study = open_study(optuna, args)
    try:
        best = study.best_trial
    except ValueError:
        sys.exit("tune.py: the study has no complete trial yet")
    os.makedirs(args.out, exist_ok=True)
    best_json = os.path.join(args.out, "best.json")
    write_text_atomic(best_json, best.user_attrs["rcac_config"])
    px4 = os.path.join(args.out, "best.px4.params")
    write_atomic(px4, lambda tmp: subprocess.run(
        [program_path(args), "--rcac-config", best_json, "--write-px4-params", tmp], check=True))
    trials = study.get_trials(deepcopy=False)
    counts = {}
    for t in trials:
        counts[t.state.name] = counts.get(t.state.name, 0) + 1
    record = {"study": STUDY, "storage": storage_text(args), "settings": study.user_attrs["settings"],
              "best": {"number": best.number, "value": best.value, "params": best.params,
                       "flights": best.user_attrs.get("flights")},
              "trials": counts}
    write_text_atomic(os.path.join(args.out, "best.trial.json"), json.dumps(record, indent=2) + "\n")
    lines = ["# RCAC hyperparameter search (scripts/tune.py)", "",
             "Study `%s`, storage `%s`; trials by state: %s." % (
                 STUDY, storage_text(args), ", ".join("%s %d" % kv for kv in sorted(counts.items()))),
             "", "Settings: `%s`" % json.dumps(study.user_attrs["settings"]), "",
             "Best trial %d, objective %.6g:" % (best.number, best.value), "",
             "| parameter | value |", "|---|---|"]
    for k, v in sorted(best.params.items()):
        lines.append("| %s | %s |" % (k, ("%.6g" % v) if isinstance(v, float) else v))
    lines += ["", "| alpha | seed | J_r [m] | J_omega [rad/s] | flight score |", "|---|---|---|---|---|"]
    for fl in best.user_attrs.get("flights", []):
        lines.append("| %g | %d | %.6g | %.6g | %.6g |" % (fl["alpha"], fl["seed"], fl["J_r"],
                                                         fl["J_omega"], fl["score"]))
    lines += ["", "Files: best.json (quadcopter --rcac-config), best.px4.params (PX4 parameters).", ""]
    write_text_atomic(os.path.join(args.out, "report.md"), "\n".join(lines))
    if args.figures:
        figures(optuna, study, args.out)
    print("tune.py: best trial %d, objective %.6g -> %s" % (best.number, best.value, best_json))


def figures(optuna, study, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from optuna.visualization import matplotlib as vm
    # The history drawn here rather than by Optuna's plot_optimization_history, which leaves out
    # pruned trials and puts its legend over a third of the plot: complete trials (their
    # objective), pruned ones (the running mean they were stopped at), the best so far, and the
    # legend above the axes.
    T = optuna.trial.TrialState
    fig, ax = plt.subplots(figsize=(7, 4))
    done = [t for t in study.get_trials(deepcopy=False, states=(T.COMPLETE,))]
    pruned = [t for t in study.get_trials(deepcopy=False, states=(T.PRUNED,))
              if t.intermediate_values]
    ax.plot([t.number for t in done], [t.value for t in done], "o", ms=3, color="tab:blue",
            label="complete (objective)")
    ax.plot([t.number for t in pruned],
            [t.intermediate_values[max(t.intermediate_values)] for t in pruned], "x", ms=4,
            color="tab:gray", label="pruned (running mean when stopped)")
    best, xs, ys = float("inf"), [], []
    for t in sorted(done, key=lambda t: t.number):
        best = min(best, t.value)
        xs.append(t.number)
        ys.append(best)
    ax.step(xs, ys, where="post", color="tab:red", label="best so far")
    values = [t.value for t in done] + [t.intermediate_values[max(t.intermediate_values)]
                                        for t in pruned]
    # A log scale when the values span more than a decade (failed flights score 10, good ones
    # a few hundredths), else the linear scale reads better.
    log = values and min(values) > 0 and max(values) > 10 * min(values)
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("trial")
    ax.set_ylabel("objective (log scale)" if log else "objective")
    ax.legend(fontsize=7, ncol=3, loc="lower left", bbox_to_anchor=(0, 1.01), frameon=False)
    fig.tight_layout()
    save_png(fig, os.path.join(out, "optimization_history.png"))
    plt.close("all")
    try:
        # fANOVA fits a random forest: a fixed seed makes the figure reproducible from the study.
        ax = vm.plot_param_importances(
            study, evaluator=optuna.importance.FanovaImportanceEvaluator(seed=0))
        ax.figure.set_size_inches(7, 4)
        ax.figure.tight_layout()
        save_png(ax.figure, os.path.join(out, "param_importances.png"))
    except (ImportError, RuntimeError, ValueError) as e:
        print("tune.py: no parameter importances (%s)" % e, file=sys.stderr)
    plt.close("all")


def save_png(fig, path):
    write_atomic(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))


def score(args):
    with open(args.config) as f:
        doc = json.load(f)
    value, flights = evaluate(args, doc)
    for fl in flights:
        print("alpha %g seed %d: J_r %.17g J_omega %.17g score %.17g" % (
            fl["alpha"], fl["seed"], fl["J_r"], fl["J_omega"], fl["score"]))
    print("objective %r" % value)
    return value


# --------------------------------------------------------------------------------------------

def floats(text):
    return [float(x) for x in text.split(",") if x]


def ints(text):
    return [int(x) for x in text.split(",") if x]


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """The description as written, and every option's default in its help (but an empty one:
    those options say in their help what empty means)."""

    def _get_help_string(self, action):
        if action.default in (None, "", False):
            return action.help
        return super()._get_help_string(action)


def parser():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=HelpFormatter)
    ap.add_argument("command", nargs="?", default="run", choices=["run", "export", "score"],
                    help="run: run or continue the study, then export; export: write best.json, "
                    "best.px4.params, report.md and figures of the study as it stands; score: fly "
                    "one hyperparameter file over the search set and print its objective")
    ap.add_argument("config", nargs="?", help="score: the hyperparameter file to fly")
    ap.add_argument("--out", default="tune-out", help="results folder (and the default SQLite study)")
    ap.add_argument("--storage", default="", help="Optuna storage URL (empty: sqlite:///OUT/study.db; "
                    "postgresql://user:password@host:port/db shares one study between machines, "
                    "docs/tuning.md)")
    ap.add_argument("--trials", type=int, default=60, help="finished trials the study should have")
    ap.add_argument("--workers", type=int, default=1, help="local worker processes")
    ap.add_argument("--max-own-trials", type=int, default=0,
                    help="this worker starts at most N trials, then leaves with exit status 0 "
                    "even though the study may be short of --trials (0: no limit)")
    ap.add_argument("--worker-index", type=int, default=0,
                    help="this worker's index (sampler seed offset; one per task of a job array)")
    ap.add_argument("--spawned", action="store_true", help=argparse.SUPPRESS)   # a --workers child
    ap.add_argument("--sampler", default="tpe", choices=["tpe", "cmaes", "random"],
                    help="Optuna sampler")
    ap.add_argument("--seed", type=int, default=1, help="sampler seed")
    ap.add_argument("--startup", type=int, default=8, help="random trials before TPE/CMA-ES and pruning")
    ap.add_argument("--space", default="rate", choices=["rate", "all"],
                    help="rate: the rate loop and the pitch-rate deadzone; all: also P0 and R_u "
                    "of the three outer loops")
    # String defaults: argparse converts them with `type`, and the help shows them as typed.
    ap.add_argument("--alphas", type=floats, default="1,0.5",
                    help="comma-separated alphas of the search (each flight's --alpha)")
    ap.add_argument("--seeds", type=ints, default="101,102,103",
                    help="comma-separated noise seeds of the search")
    ap.add_argument("--duration", type=float, default=400.0,
                    help="s per flight: the mission (~87 s), then a hover at its last waypoint up "
                    "to this time, as docs/results.md's experiment (0: the mission only, landing)")
    ap.add_argument("--gyro-noise", type=float, default=0.05,
                    help="gyro white-noise sigma of every flight, rad/s (the experiment's 0.05; "
                    "the program's own default is 0.01)")
    ap.add_argument("--float", action=argparse.BooleanOptionalAction, default=True,
                    help="fly the autopilot in single precision (as on the flight computer)")
    ap.add_argument("--w-omega", type=float, default=1.0, help="weight w of J_omega")
    ap.add_argument("--drift-weight", type=float, default=1.0,
                    help="penalty per unit of |pitch_gain_growth| above the allowance")
    ap.add_argument("--drift-allowance", type=float, default=0.02,
                    help="|pitch_gain_growth| allowed without penalty")
    ap.add_argument("--oscillation-penalty", type=float, default=1.0,
                    help="added to a flight's score when the program detects a sustained oscillation")
    ap.add_argument("--max-position-error", type=float, default=3.0,
                    help="m: a flight farther than this from its path failed")
    ap.add_argument("--flight-args", default="", type=lambda s: s.split(),
                    help="extra quadcopter flags for every flight (one string)")
    ap.add_argument("--program", default=DEFAULT_PROGRAM, help="the quadcopter program")
    ap.add_argument("--no-export", action="store_true", help="run: do not write the results")
    ap.add_argument("--figures", action=argparse.BooleanOptionalAction, default=True,
                    help="export: also write optimization_history.png and param_importances.png")
    return ap


def check_args(args):
    if not (math.isfinite(args.gyro_noise) and args.gyro_noise >= 0):
        sys.exit("tune.py: --gyro-noise: must be finite and >= 0")
    if not (math.isfinite(args.duration) and args.duration >= 0):
        sys.exit("tune.py: --duration: must be finite and >= 0")
    for flag in ("--gyro-noise", "--duration", "--seed", "--alpha", "--rcac-config", "--summary"):
        if any(a == flag or a.startswith(flag + "=") for a in args.flight_args):
            sys.exit("tune.py: --flight-args: %s is set by tune.py itself (use its own option)" % flag)


def main():
    # Ctrl-C (SIGINT) and SIGTERM stop the run at its next flight, with one line, no traceback.
    signal.signal(signal.SIGINT, on_stop_signal)
    signal.signal(signal.SIGTERM, on_stop_signal)
    args = parser().parse_args()
    check_args(args)
    try:
        if args.command == "score":
            if not args.config:
                sys.exit("tune.py score: give the hyperparameter file")
            score(args)
        elif args.command == "export":
            export(args)
        else:
            if args.trials < 1 or args.workers < 1:
                sys.exit("tune.py: --trials and --workers must be >= 1")
            if args.max_own_trials < 0:
                sys.exit("tune.py: --max-own-trials must be >= 0")
            run(args)
    except Interrupted:
        # Further signals while this reports are noted, not raised.
        STOP["in_flight"] = False
        if args.command == "run" and not args.spawned:
            optuna = load_optuna()
            n = len(finished(optuna, open_study(optuna, args)))
            print("tune.py: interrupted: %d of %d trials finished; rerun the same command to resume"
                  % (n, args.trials), file=sys.stderr, flush=True)
        elif not args.spawned:
            print("tune.py: interrupted", file=sys.stderr, flush=True)
        sys.exit(128 + STOP["signal"])


if __name__ == "__main__":
    main()
