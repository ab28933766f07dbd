"""``python -m launch experiment NAME``: one of the paper's experiments, its trials on Ray.

Each trial is a ``python -m launch`` run (launch.trials) and one Ray task asking for CPUs in
proportion to its processes (``--cpus-per-process``, capped at the largest node so a trial always
fits); Ray decides how many run at once.  ``ray.init()`` starts Ray on this machine unless
``--address`` names a cluster, whose nodes must all see ``--out`` at the same path (a shared file
system) and have keepaway installed.

Rerunning the same command (same ``--out``) skips the trials whose run directory is complete and
starts the others again from nothing.  A trial that fails is run once more, then reported with
the end of its log while the others go on.  Ctrl-C cancels every task: each stops its launcher's
process group, and a local Ray is shut down.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
import zlib
from pathlib import Path

from launch import trials as tr
from launch.catalog import EXPERIMENTS, Condition, Experiment
from launch.kwy import CYCLE_SECONDS, KwyLog
from launch.options import LAUNCH_PROFILE
from launch.progress import Progress, _hms

CPUS_PER_PROCESS = 0.14
"""A 3v2 trial (7 processes) asks for about one CPU.  Alone it keeps ~1.4 cores busy, but two
side by side on two cores lose nothing of the total rate (bench/bench_experiment.py), so one CPU
a trial lets Ray run as many as there are cores."""
RAY_OBJECT_STORE = 100 * 1024 * 1024
"""Trials pass only small dicts through Ray: a small object store keeps a local Ray light."""
RAY_SYSTEM = {"worker_niceness": 0}
"""Ray starts its workers 15 nice levels down by default, and a trial (the launcher and its
stack) would inherit that: on a machine doing anything else its synchronous cycles then wait
behind every other process (10x fewer cycles/s at load 50).  A local Ray's trials run at the
experiment's own priority; a cluster's nodes need ``RAY_worker_niceness=0 ray start ...``."""


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m launch experiment",
        description="Run one of the paper's experiments (its trials as Ray tasks), draw its "
                    "figure and write its results beside the paper's. 'list' names them all.")
    p.add_argument("name", choices=["list", *EXPERIMENTS], help="an experiment, or list")
    b = p.add_argument_group("budget (defaults: the paper's)")
    b.add_argument("--trials", type=int, metavar="N", help="trials per condition")
    m = b.add_mutually_exclusive_group()
    m.add_argument("--sim-hours", type=float, metavar="H",
                   help="every trial runs at most H simulated hours")
    m.add_argument("--episodes", type=int, metavar="N", help="every trial runs N episodes")
    b.add_argument("--only", metavar="KEY[,KEY]",
                   help="only these conditions (their keys: experiment list)")
    r = p.add_argument_group("where and how")
    r.add_argument("--out", type=Path, help="result folder (default experiments/<name>-<date>/; "
                                             "given again, the experiment resumes)")
    r.add_argument("--address", help="an existing Ray cluster (default: start Ray here)")
    r.add_argument("--cpus-per-process", type=float, default=CPUS_PER_PROCESS,
                   help=f"CPUs a trial asks per process it runs (default {CPUS_PER_PROCESS})")
    r.add_argument("--num-cpus", type=int, help="CPUs of a local Ray (default all)")
    r.add_argument("--launch-arg", action="append", default=[], metavar="ARG",
                   help="an extra option for every trial's launcher, e.g. "
                        "--launch-arg=--think-timeout=5 (repeatable)")
    r.add_argument("--progress-every", type=float, default=10.0, metavar="SECONDS")
    return p


# ------------------------------------------------------------------------------ trials
def seed_of(exp: Experiment, j: int) -> int:
    """Trial j of every condition gets the same seed (so conditions meet the same see phases),
    fixed by the experiment's name so that a rerun is the same experiment."""
    return zlib.crc32(exp.name.encode()) % 1_000_000 * 100 + j


def trials_of(exp: Experiment, a: argparse.Namespace, out: Path) -> list[tr.Trial]:
    """The experiment's trials under the budget of ``a``, in the order they may start."""
    wanted = set(a.only.split(",")) if a.only else None
    if wanted and wanted - {c.key for c in exp.conditions}:
        raise SystemExit(f"experiment: --only {a.only}: {exp.name} has the conditions "
                         f"{', '.join(c.key for c in exp.conditions)}")
    keys = {c.key for c in exp.conditions if wanted is None or c.key in wanted}
    for c in exp.conditions:
        if c.key in keys and c.frozen_from:
            keys.add(c.frozen_from)  # its trained weights come first
    out_trials = []
    for c in exp.conditions:
        if c.key not in keys:
            continue
        for j in range(1, (a.trials or c.trials) + 1):
            out_trials.append(_trial(exp, c, j, a, out))
    return out_trials


def _trial(exp: Experiment, c: Condition, j: int, a: argparse.Namespace, out: Path) -> tr.Trial:
    run_dir = (out / c.key / f"trial-{j}").resolve()
    episodes = a.episodes
    hours = None if episodes else min(c.hours, a.sim_hours or c.hours)
    bound = ["--episodes", str(episodes)] if episodes else ["--sim-hours", f"{hours:g}"]
    argv = [*c.args, *bound, "--seed", str(seed_of(exp, j)), "--progress-every", "30"]
    needs = None
    if c.frozen_from:
        needs = f"{c.frozen_from}/trial-{j}"
        argv += ["--load-weights", str(frozen_weights_dir(out, c, j)),
                 "--freeze-keepers", ",".join(map(str, c.frozen))]
    argv += a.launch_arg
    if not any(x == "--rules" or x.startswith("--rules=") for x in argv):
        argv += ["--rules", LAUNCH_PROFILE]  # written out, so a rerun keeps it if the default moves
    return tr.Trial(f"{c.key}/trial-{j}", c.key, j, run_dir, tuple(argv), episodes, hours,
                    c.processes, needs)


def frozen_weights_dir(out: Path, c: Condition, j: int) -> Path:
    return (out / c.key / f"trial-{j}-frozen-weights").resolve()


def _lend_weights(out: Path, exp: Experiment, t: tr.Trial) -> None:
    """Copy the frozen keepers' final weights from the trial they come from (only theirs: the
    learning keepers start from zero)."""
    import shutil
    c = exp.condition(t.condition)
    src = (out / c.frozen_from / f"trial-{t.index}" / "weights").resolve()
    dst = frozen_weights_dir(out, c, t.index)
    dst.mkdir(parents=True, exist_ok=True)
    for i in c.frozen:
        shutil.copy2(src / f"keeper-{i}.w", dst / f"keeper-{i}.w")


def cost(exp: Experiment) -> tuple[int, float]:
    """(trials, simulated hours) of the experiment at the paper's defaults."""
    return (sum(c.trials for c in exp.conditions),
            sum(c.trials * c.hours for c in exp.conditions))


def list_experiments() -> str:
    lines = [f"{'name':18} {'trials':>6} {'sim h':>7}  what (paper section)"]
    for e in EXPERIMENTS.values():
        n, h = cost(e)
        lines.append(f"{e.name:18} {n:6d} {h:7.0f}  {e.title} ({e.section})")
        keys = [c.key for c in e.conditions]
        shown = ", ".join(keys) if len(keys) <= 10 else \
            f"{len(keys)}: {', '.join(keys[:3])}, ..., {keys[-1]}"
        lines.append(f"{'':33}conditions: {shown}")
    return "\n".join(lines)


# ------------------------------------------------------------------------------ Ray
class Cancelled(Exception):
    """SIGINT or SIGTERM reached the experiment."""


_STOP: list[str] = []
"""The signal that asked the experiment to stop; the scheduler's loop checks it every half
second (an exception raised inside a Ray call from a signal handler would be garbled)."""


def _on_signal(signum, frame):
    _STOP.append(signal.Signals(signum).name)


def start_ray(a: argparse.Namespace):
    """Ray: the caller's own if it already started one (left running), a cluster's, or a
    local one.  Returns (ray, whether to shut it down at the end)."""
    import ray
    if ray.is_initialized():
        return ray, False
    if a.address:
        ray.init(address=a.address, logging_level="warning", log_to_driver=False)
        return ray, True
    for attempt in (1, 2):
        try:
            ray.init(num_cpus=a.num_cpus, include_dashboard=False, logging_level="warning",
                     object_store_memory=RAY_OBJECT_STORE, log_to_driver=False,
                     _system_config=RAY_SYSTEM)
            return ray, True
        except Exception as e:  # Ray waits 30 s for its raylet: too short on a loaded machine
            ray.shutdown()
            if attempt == 2:
                raise
            print(f"experiment: Ray did not start ({e}); trying once more", flush=True)


def node_cpus(ray) -> float:
    """The largest node's CPUs: no trial asks for more, so every trial fits somewhere."""
    return max((n["Resources"].get("CPU", 0.0) for n in ray.nodes() if n.get("Alive")),
               default=1.0)


def _hours(t: tr.Trial) -> float:
    return tr.progress_of(t)[1] * CYCLE_SECONDS / 3600.0


class Scheduler:
    """Submits the trials (a trial that lends weights first), retries a failure once, prints
    one progress line for the whole experiment."""

    def __init__(self, ray, exp: Experiment, trials: list[tr.Trial], out: Path,
                 a: argparse.Namespace) -> None:
        self.ray, self.exp, self.out, self.a = ray, exp, out, a
        self.trials = {t.name: t for t in trials}
        self.cap = node_cpus(ray)
        self.task = ray.remote(tr.run_trial)
        self.done = {t.name for t in trials if tr.is_complete(t)}
        self.hours_done = {n: _hours(self.trials[n]) for n in self.done}
        self.skipped = set(self.done)
        self.failed: dict[str, str] = {}
        self.waiting = [t for t in trials if t.name not in self.done]
        self.refs: dict = {}
        self.attempts: dict[str, int] = {}
        self.progress: dict[str, Progress] = {}
        self.t0 = time.monotonic()

    def say(self, msg: str) -> None:
        print(f"experiment {self.exp.name}: {msg}", flush=True)

    def cpus(self, t: tr.Trial) -> float:
        return min(self.cap, t.processes * self.a.cpus_per_process)

    def submit_ready(self) -> None:
        for t in list(self.waiting):
            if t.needs and t.needs not in self.done:
                if t.needs in self.failed:
                    self.waiting.remove(t)
                    self.failed[t.name] = f"not run: {t.needs}, whose weights it plays, failed"
                continue
            self.waiting.remove(t)
            tr.clear(t.run_dir)
            if t.needs:
                _lend_weights(self.out, self.exp, t)
            ref = self.task.options(num_cpus=self.cpus(t), max_retries=0).remote(t)
            self.refs[ref] = t
            self.attempts[t.name] = self.attempts.get(t.name, 0) + 1

    def collect(self, timeout: float) -> None:
        if not self.refs:
            time.sleep(timeout)
            return
        ready, _ = self.ray.wait(list(self.refs), num_returns=1, timeout=timeout)
        for ref in ready:
            t = self.refs.pop(ref)
            self.progress.pop(t.name, None)
            try:
                res = self.ray.get(ref)
            except Exception as e:  # the task itself failed (a worker died, say)
                res = {"status": None, "log": f"{type(e).__name__}: {e}"}
            if res["status"] == 0 and tr.is_complete(t):
                self.done.add(t.name)
                self.hours_done[t.name] = _hours(t)
                self.say(f"{t.name} done")
                continue
            why = (f"exit status {res['status']}" if res["status"] != 0
                   else "ended before its bound")
            if self.attempts[t.name] < 2:
                last = "\n".join("    | " + line for line in res["log"].splitlines()[-3:])
                self.say(f"{t.name} failed ({why}); running it again. It ended:\n{last}")
                self.waiting.insert(0, t)
            else:
                self.failed[t.name] = f"{why}; the end of {t.run_dir / 'launch.log'}:\n" + \
                    "\n".join("    | " + line for line in res["log"].splitlines())
                self.say(f"{t.name} failed twice ({why}); the others go on")

    def running(self) -> list[tr.Trial]:
        return [t for t in self.refs.values() if (t.run_dir / "launch.log").exists()]

    def line(self) -> str:
        run = self.running()
        etas = []
        goal = sum(t.hours or 0.0 for t in self.trials.values())
        done_h = sum(self.hours_done.values())
        for t in run:
            p = self.progress.get(t.name)
            if p is None:
                p = self.progress[t.name] = Progress(KwyLog(t.run_dir / "keepaway.kwy"),
                                                     t.episodes, t.hours)
            p.log.poll()
            p.sample()
            done_h += p.log.sim_hours if t.hours is None else min(p.log.sim_hours, t.hours)
            etas.append(p.eta())
        n_wait = len(self.waiting) + len(self.refs) - len(run)
        parts = [f"[{_hms(time.monotonic() - self.t0)}] trials {len(self.done)} done",
                 f"{len(run)} running", f"{n_wait} waiting"]
        if self.failed:
            parts.append(f"{len(self.failed)} failed")
        parts.append(f"sim {done_h:.2f}" + (f"/{goal:.2f} h" if goal else " h"))
        known = [e for e in etas if e is not None]
        if known:
            parts.append(f"slowest trial ETA {_hms(max(known))}")
        return ", ".join(parts)

    def run(self) -> None:
        if self.skipped:
            self.say(f"{len(self.skipped)} of {len(self.trials)} trials already complete in "
                     f"{self.out}; skipping them")
        next_line = 0.0
        while self.waiting or self.refs:
            if _STOP:
                raise Cancelled(_STOP[0])
            self.submit_ready()
            self.collect(0.5)
            for t in self.running():
                p = self.progress.get(t.name)
                if p is not None:
                    p.log.poll()
                    p.sample()
            if time.monotonic() >= next_line:
                self.say(self.line())
                next_line = time.monotonic() + self.a.progress_every
        self.say(self.line())

    def cancel(self) -> None:
        """Every task stops its launcher (within launch.trials.STOP_GRACE); whatever a run
        directory still records as alive after that is killed (a terminal's Ctrl-C also reaches
        a local Ray's own processes, which may be gone before the tasks are cancelled)."""
        refs = list(self.refs)
        try:
            for ref in refs:
                self.ray.cancel(ref)
            if refs:
                self.ray.wait(refs, num_returns=len(refs), timeout=tr.STOP_GRACE + 3)
        except Exception:  # Ray itself is going: the launchers get their parent's death signal
            if self.a.address:
                return
            tr.wait_recorded([t.run_dir for t in self.refs.values()], tr.STOP_GRACE + 3)
        if not self.a.address:  # pids.json names processes of this host only with a local Ray
            for t in self.refs.values():
                tr.kill_recorded(t.run_dir)


def main(argv: list[str]) -> int:
    a = parser().parse_args(argv)
    a.argv = list(argv)
    if a.name == "list":
        print(list_experiments())
        return 0
    exp = EXPERIMENTS[a.name]
    if (a.trials is not None and a.trials < 1) or (a.episodes is not None and a.episodes < 1) \
            or (a.sim_hours is not None and a.sim_hours <= 0):
        raise SystemExit("experiment: --trials, --episodes and --sim-hours must be positive")
    out = a.out or Path("experiments") / f"{exp.name}-{time.strftime('%Y%m%d')}"
    out.mkdir(parents=True, exist_ok=True)
    trials = trials_of(exp, a, out)
    n, h = len(trials), sum(t.hours or 0 for t in trials)
    print(f"experiment {exp.name}: {exp.title} (paper section {exp.section}); {n} trials"
          + (f", {h:g} simulated hours" if h else f" of {a.episodes} episodes")
          + f"; results in {out}", flush=True)
    old = {s: signal.signal(s, _on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    ray = sched = None
    own = False
    _STOP.clear()
    try:
        ray, own = start_ray(a)
        for s in old:
            signal.signal(s, _on_signal)  # after Ray's own set-up
        sched = Scheduler(ray, exp, trials, out, a)
        sched.run()
    except (Cancelled, KeyboardInterrupt) as e:
        for s in old:
            signal.signal(s, signal.SIG_IGN)  # a second Ctrl-C must not cut the clean-up short
        print(f"experiment {exp.name}: {e or 'interrupted'}: stopping every trial", flush=True)
        if sched is not None:
            sched.cancel()
        if own:
            ray.shutdown()
        if sched is not None and sched.done:
            _report(exp, trials, out, sched.done, a, "the trials complete so far: ")
        return 128 + (signal.Signals[_STOP[0]] if _STOP else signal.SIGINT)
    finally:
        for s, hnd in old.items():
            signal.signal(s, hnd)
    if own:
        ray.shutdown()
    _report(exp, trials, out, sched.done, a)
    for name, why in sched.failed.items():
        print(f"experiment {exp.name}: {name} FAILED: {why}", file=sys.stderr, flush=True)
    return 1 if sched.failed else 0


def _report(exp: Experiment, trials: list[tr.Trial], out: Path, done: set[str],
            a: argparse.Namespace, what: str = "") -> None:
    from launch import report
    paths = report.write(exp, trials, out, done, a)
    print(f"experiment {exp.name}: {what}wrote {', '.join(str(p) for p in paths)}", flush=True)
