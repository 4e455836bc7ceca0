#!/usr/bin/python3
"""scripts/tune.py under test (CTest: tests/tune.cmake), one case per invocation:

  resume  a small study run twice into one SQLite file: the second run continues the first
          (its trials kept as they were, numbered on, the total as asked)
  kill    a worker SIGKILLed mid-trial and the command restarted: every finished trial kept,
          the killed trial's parameters flown exactly once more, none duplicated
  refly   the exported best.json flown by the quadcopter program gives exactly the recorded
          J_r, J_omega of every flight of the best trial, and their objective its value
  workers --workers 2 on one SQLite study: the trial count as asked, both workers contributed,
          every progress line labelled by its worker, the results exported once (by the parent)
  killworkers  --workers 2 with both workers SIGKILLed mid-study: a non-zero exit status, one
          line with the trials finished of those asked, no export, the workers' temporary folders
          removed; the same command then completes the study
  interrupt    Ctrl-C (SIGINT to the process group) during --workers 2: exit status 130, no
          traceback, one "interrupted: N of M trials finished" line; the rerun completes the study
  crash   a flight that crashes (a rotor lost in flight) scores as failed, and so does a whole
          mission that did not complete; a resume with another --gyro-noise is refused
  space   the search space against the program's schema (`quadcopter schema`): both spaces fit,
          a range outside a field's bounds, a path the file does not have and a deadzone kind it
          does not take are each reported; a trial's document at the ends of every range is one
          the program reads

usage: test_tune.py CASE --program PATH/TO/quadcopter
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
TUNE = os.path.join(ROOT, "scripts", "tune.py")
sys.path.insert(0, os.path.join(ROOT, "scripts"))

import optuna  # noqa: E402
import tune  # noqa: E402

optuna.logging.set_verbosity(optuna.logging.WARNING)
FINISHED = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)
# Short flights: a trial is a few tenths of a second. The gyro noise is tune.py's default (0.05).
SMALL = ["--seeds", "1", "--alphas", "1,0.5", "--duration", "8", "--startup", "3", "--no-figures"]


def command(program, out, trials, extra=()):
    return [sys.executable, TUNE, "run", "--program", program, "--out", out,
            "--trials", str(trials)] + SMALL + list(extra)


def load(out):
    return optuna.load_study(study_name=tune.STUDY,
                             storage="sqlite:///" + os.path.join(out, "study.db"))


def snapshot(study):
    """number -> (state, params, value) of every finished trial."""
    return {t.number: (t.state.name, t.params, t.value)
            for t in study.get_trials(deepcopy=False, states=FINISHED)}


def check(cond, what):
    if not cond:
        print("FAILED: " + what, file=sys.stderr)
        sys.exit(1)
    print("ok: " + what)


def no_duplicates(study):
    params = [json.dumps(t.params, sort_keys=True)
              for t in study.get_trials(deepcopy=False, states=FINISHED)]
    check(len(params) == len(set(params)), "no parameter set flown twice (%d finished)" % len(params))


def case_resume(program, out):
    subprocess.run(command(program, out, 3), check=True)
    first = snapshot(load(out))
    check(len(first) == 3, "first run: 3 finished trials")
    subprocess.run(command(program, out, 5), check=True)
    second = snapshot(load(out))
    check(len(second) == 5, "second run: 5 finished trials in the same study")
    check(all(second[n] == first[n] for n in first), "the first run's trials kept unchanged")
    check(sorted(second) == [0, 1, 2, 3, 4], "the second run numbered on from the first")
    no_duplicates(load(out))
    # The gyro noise is part of the objective: a resume with another one is refused, untouched.
    r = subprocess.run(command(program, out, 6, ["--gyro-noise", "0.01"]), stderr=subprocess.PIPE,
                       text=True)
    check(r.returncode != 0 and "other settings" in r.stderr and '"gyro_noise": 0.05' in r.stderr,
          "a resume with --gyro-noise 0.01 refused (stored 0.05)")
    check(snapshot(load(out)) == second, "the refused resume left the study as it was")


def case_kill(program, out):
    trials = 7
    # Longer flights here, so that the kill lands inside a trial.
    cmd = command(program, out, trials) + ["--duration", "40"]
    p = subprocess.Popen(cmd)
    before = {}
    deadline = time.time() + 120
    while time.time() < deadline:
        time.sleep(0.05)
        if not os.path.exists(os.path.join(out, "study.db")):
            continue
        try:
            s = load(out)
            done = snapshot(s)
            running = s.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,))
        except Exception:  # the study is being created
            continue
        # Killed inside its flights: every parameter suggested (rate space: 5).
        if len(done) >= 2 and running and len(running[0].params) == 5:
            os.kill(p.pid, signal.SIGKILL)
            p.wait()
            killed = running[0]
            before = done
            break
    check(before, "killed the worker while a trial was running, after 2 finished")
    # The trial the kill left is RUNNING until its heartbeat goes stale.
    s = load(out)
    check(s.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)),
          "the killed trial is left RUNNING")
    subprocess.run(cmd, check=True)
    s = load(out)
    after = snapshot(s)
    check(len(after) == trials, "restart: %d finished trials" % trials)
    check(all(after[n] == before[n] for n in before), "every trial finished before the kill kept")
    failed = s.get_trials(deepcopy=False, states=(optuna.trial.TrialState.FAIL,))
    check([t.number for t in failed] == [killed.number], "only the killed trial marked FAIL")
    retried = [t for t in s.get_trials(deepcopy=False, states=FINISHED)
               if t.system_attrs.get("failed_trial") == killed.number]
    if not (len(retried) == 1 and retried[0].params == failed[0].params):
        for t in s.get_trials(deepcopy=False):
            print(t.number, t.state.name, t.params, t.system_attrs, file=sys.stderr)
    check(len(retried) == 1 and retried[0].params == failed[0].params and failed[0].params,
          "the killed trial's parameters flown exactly once more")
    check(not s.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,
                                                   optuna.trial.TrialState.WAITING)),
          "nothing left running or waiting")
    no_duplicates(s)


def case_refly(program, out):
    subprocess.run(command(program, out, 4), check=True)
    rec = json.load(open(os.path.join(out, "best.trial.json")))
    best = load(out).best_trial
    check(rec["best"]["number"] == best.number, "best.trial.json names the best trial")
    args = tune.parser().parse_args(["score", os.path.join(out, "best.json"), "--program", program]
                                    + [a for a in SMALL if a != "--no-figures"])
    total = 0.0
    for fl in best.user_attrs["flights"]:
        cmd = [program, "--rcac-config", os.path.join(out, "best.json"), "--summary", "-", "-q", "--allow-incomplete",
               "--seed", str(fl["seed"]), "--alpha", repr(fl["alpha"]), "--duration", "8", "--float",
               "--gyro-noise", "0.05"]
        s = json.loads(subprocess.run(cmd, stdout=subprocess.PIPE, check=True, text=True).stdout)
        check(s["J_r"] == fl["J_r"] and s["J_omega"] == fl["J_omega"],
              "quadcopter --rcac-config best.json, alpha %g seed %d: J_r %r J_omega %r as recorded"
              % (fl["alpha"], fl["seed"], s["J_r"], s["J_omega"]))
        total += tune.flight_score(s, args)[0]
    value = total / len(best.user_attrs["flights"])
    check(value == best.value, "the re-flown objective %r is the recorded %r" % (value, best.value))
    out_score = subprocess.run([sys.executable, TUNE, "score", os.path.join(out, "best.json"),
                                "--program", program] + [a for a in SMALL if a != "--no-figures"],
                               stdout=subprocess.PIPE, check=True, text=True).stdout
    check(float(out_score.strip().split()[-1]) == best.value, "tune.py score gives the same value")
    check(os.path.getsize(os.path.join(out, "best.px4.params")) > 0, "best.px4.params written")


def case_workers(program, out):
    r = subprocess.run(command(program, out, 8, ["--workers", "2"]), check=True,
                       stdout=subprocess.PIPE, text=True)
    print(r.stdout)
    lines = r.stdout.splitlines()
    trial_lines = [l for l in lines if " trial " in l and "finished |" in l]
    check(trial_lines and all(l.startswith("[worker 0] ") or l.startswith("[worker 1] ")
                              for l in trial_lines), "every progress line names its worker")
    check(sum("best trial" in l for l in lines) == 1, "the results exported once")
    check(any(l.startswith("tune.py: ") and " of 8 trials finished" in l for l in lines),
          "the count of finished trials printed")
    s = load(out)
    done = s.get_trials(deepcopy=False, states=FINISHED)
    check(8 <= len(done) <= 9, "8 finished trials (a second worker may start one more): %d" % len(done))
    workers = {t.user_attrs["worker"].split(":")[-1] for t in done}
    check(workers == {"0", "1"}, "both workers contributed trials: %s" % sorted(workers))
    no_duplicates(s)


def children(pid):
    """Process ids whose parent is pid (from /proc)."""
    kids = []
    for name in os.listdir("/proc"):
        if name.isdigit():
            try:
                with open("/proc/%s/stat" % name) as f:
                    stat = f.read()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                kids.append(int(name))
    return kids


def wait_running(out, p, finished_at_least):
    """Waits until the study has finished_at_least trials and one RUNNING with all its
    parameters (inside its flights); False if p ended first or two minutes passed."""
    deadline = time.time() + 120
    while time.time() < deadline and p.poll() is None:
        time.sleep(0.05)
        if not os.path.exists(os.path.join(out, "study.db")):
            continue
        try:
            s = load(out)
            done = snapshot(s)
            running = s.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,))
        except Exception:  # the study is being created
            continue
        if len(done) >= finished_at_least and running and len(running[0].params) == 5:
            return True
    return False


def scratch_left(pids):
    root = tempfile.gettempdir()
    return [n for n in os.listdir(root) for pid in pids if n.startswith("rcac-tune-%d-" % pid)]


def case_killworkers(program, out):
    trials = 12
    cmd = command(program, out, trials, ["--workers", "2", "--duration", "40"])
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    check(wait_running(out, p, 2), "a trial running after 2 finished")
    workers = children(p.pid)
    check(len(workers) == 2, "two worker processes: %s" % workers)
    for w in workers:
        os.kill(w, signal.SIGKILL)
    stdout, stderr = p.communicate()
    print(stdout + stderr)
    check(p.returncode != 0, "the killed search exits with status %d" % p.returncode)
    check("best trial" not in stdout + stderr, "nothing exported")
    check(" of %d trials finished" % trials in stderr and "SIGKILL" in stderr,
          "one line: trials finished of those asked, the workers killed")
    check(not scratch_left(workers), "the killed workers' temporary folders removed")
    r = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
    print(r.stdout)
    check(r.returncode == 0 and "best trial" in r.stdout, "the rerun completes and exports")
    s = load(out)
    check(trials <= len(s.get_trials(deepcopy=False, states=FINISHED)) <= trials + 1,
          "the rerun reaches %d finished trials" % trials)


def case_interrupt(program, out):
    trials = 12
    cmd = command(program, out, trials, ["--workers", "2", "--duration", "40"])
    # A session of its own, so that the SIGINT reaches the whole group as Ctrl-C in a terminal.
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    check(wait_running(out, p, 2), "a trial running after 2 finished")
    os.killpg(p.pid, signal.SIGINT)
    stdout, stderr = p.communicate()
    print(stdout + stderr)
    check(p.returncode == 130, "exit status 130 after Ctrl-C (%d)" % p.returncode)
    check("Traceback" not in stdout + stderr, "no traceback")
    check(sum("interrupted" in l for l in (stdout + stderr).splitlines()) <= 3,
          "one line each at most from the parent and the two workers")
    check(" of %d trials finished; rerun the same command to resume" % trials in stderr,
          "the parent's line counts the finished trials")
    check("best trial" not in stdout, "nothing exported")
    r = subprocess.run(cmd, stdout=subprocess.PIPE, text=True)
    check(r.returncode == 0, "the rerun completes")
    s = load(out)
    check(trials <= len(s.get_trials(deepcopy=False, states=FINISHED)) <= trials + 1,
          "the rerun reaches %d finished trials" % trials)
    check(not s.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,
                                                   optuna.trial.TrialState.WAITING)),
          "nothing left running or waiting (the interrupted trials' parameters flown)")


def case_crash(program, out):
    paper = os.path.join(out, "paper.json")
    subprocess.run([program, "--write-rcac-config", paper], check=True)
    args = tune.parser().parse_args(["score", paper, "--program", program])
    # Rotor 0 loses all its thrust at 20 s, 10 m up: the vehicle falls to the ground while the
    # mission's set-point is still in the air (an unplanned touchdown), 30 s of the mission.
    crash = ["--seed", "1", "--alpha", "1", "--gyro-noise", "0.05", "--float", "--duration", "30",
             "--rotor-fault", "0,0,20"]
    base = [program, "--rcac-config", paper, "--summary", "-", "-q", "--allow-incomplete"]
    s = json.loads(subprocess.run(base + crash, stdout=subprocess.PIPE, check=True, text=True).stdout)
    check(s["unplanned_touchdowns"] > 0, "the rotor-loss flight crashed (%d unplanned touchdowns)"
          % s["unplanned_touchdowns"])
    check(tune.flight_score(s, args) == (tune.FAILED_PENALTY, True), "the crash scores as failed")
    # Each criterion on its own, on a good flight's summary (30 s, no fault).
    good = json.loads(subprocess.run(base + crash[:-2], stdout=subprocess.PIPE, check=True,
                                     text=True).stdout)
    check(good["unplanned_touchdowns"] == 0 and good["status"] == "truncated"
          and not tune.flight_score(good, args)[1], "the same flight without the fault is not failed")
    for key, value in (("unplanned_touchdowns", 1), ("non_finite_commands", 3),
                       ("max_position_error_m", 3.5), ("status", "failed"), ("J_r", float("nan"))):
        bad = dict(good)
        bad[key] = value
        check(tune.flight_score(bad, args) == (tune.FAILED_PENALTY, True),
              "a summary with %s = %r scores as failed" % (key, value))
    whole = dict(good, duration_s=400.0, mission_duration_s=87.0, completed=False, status="completed")
    check(tune.flight_score(whole, args)[1], "a flight past the mission that did not complete it failed")
    whole["completed"] = True
    check(not tune.flight_score(whole, args)[1], "a flight past the mission that completed it did not")
    # tune.py score flies the crash as part of its set and averages the penalty in.
    text = subprocess.run([sys.executable, TUNE, "score", paper, "--program", program, "--seeds", "1",
                           "--alphas", "1", "--duration", "30", "--flight-args", "--rotor-fault 0,0,20"],
                          stdout=subprocess.PIPE, check=True, text=True).stdout
    check(float(text.strip().split()[-1]) == tune.FAILED_PENALTY, "tune.py score of the crash: %s"
          % text.strip().splitlines()[-1])


def case_space(program, out):
    class Args:
        pass
    args = Args()
    args.program = program
    schema = tune.program_schema(args)
    check(schema["rate.pitch.updater.lambda"]["min"] == 0.5 and schema["rate.pitch.deadzone.kind"]["values"]
          == ["none", "n1", "n2", "n3"], "the schema has the file's paths, bounds and deadzone spellings")
    for space in ("rate", "all"):
        errors = tune.space_errors(schema, tune.search_space(space))
        check(errors == [], "space %s fits the schema %s" % (space, errors))
    params = tune.search_space("rate")
    params[1].low = -1.0  # R_u >= 0
    params[0].targets[0].path = "rate.roll.updater.p1"
    params[3].choices = ["none", "n4"]
    params[4].low = 0.0  # a deadzone width must be > 0
    errors = tune.space_errors(schema, params)
    check(any(e.startswith("rate.ru: rate.roll.updater.ru = -1.0 is outside") for e in errors),
          "a range below a field's bound is reported: %s" % errors)
    check(any("rate.roll.updater.p1 is not a field" in e for e in errors), "an unknown path is reported")
    check(any("does not take 'n4'" in e for e in errors), "an unknown deadzone kind is reported")
    check(any(e.startswith("pitch.dz_s1: rate.pitch.deadzone.n1.s = 0.0") for e in errors),
          "a width of 0 is reported")
    # R_u of three axes, the path, the kind, and n1.s, n2.s1, n3.s1 at 0 (n3.s2 = 0 is finite).
    check(len(errors) == 8, "nothing else is reported (%d)" % len(errors))
    # The documents of the ends of every range are read by the program.
    base = json.loads(subprocess.run([program, "--write-rcac-config", "-"], stdout=subprocess.PIPE,
                                     check=True, text=True).stdout)
    check(base["rate"]["pitch"]["deadzone"]["n1"]["s"] == tune.DEADZONE_RULE_WIDTH,
          "the width search starts at the program's default width, the width rule's")
    for end in ("low", "high"):
        p = {q.name: (q.choices[-1] if q.choices else getattr(q, end)) for q in tune.search_space("all")}
        f = os.path.join(out, end + ".json")
        with open(f, "w") as fh:
            fh.write(tune.config_text(tune.config_for(base, p)))
        r = subprocess.run([program, "--rcac-config", f, "--write-rcac-config", os.devnull],
                           stderr=subprocess.PIPE, text=True)
        check(r.returncode == 0, "the document at the %s ends is accepted %s" % (end, r.stderr.strip()))


def main():
    if len(sys.argv) != 4 or sys.argv[2] != "--program":
        sys.exit(__doc__)
    case = {"resume": case_resume, "kill": case_kill, "refly": case_refly,
            "workers": case_workers, "crash": case_crash, "space": case_space,
            "killworkers": case_killworkers, "interrupt": case_interrupt}[sys.argv[1]]
    out = tempfile.mkdtemp(prefix="rcac_tune_test_")
    try:
        case(os.path.abspath(sys.argv[3]), out)
    finally:
        shutil.rmtree(out, ignore_errors=True)


if __name__ == "__main__":
    main()
