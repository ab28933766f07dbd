"""The paper's experiments (sections 5.1 and 5.3 of Stone, Sutton and Kuhlmann), as data.

An experiment is a list of conditions; a condition is a set of trials (repetitions with their own
seeds) of one ``python -m launch`` configuration, and holds the paper's figure for it.  Nothing
here runs anything: ``launch.experiment`` turns conditions into trials and ``launch.report``
compares what they measured with the numbers below.

Defaults are the paper's where it gives them; where it does not, the choice is named in the
condition's or experiment's ``note`` (``experiment list`` and results.md print them).
"""

from __future__ import annotations

from dataclasses import dataclass

from launch.benchmarks import LABELS

BENCH_HOURS = 1.5
"""Simulated hours of one benchmark trial (about 1000 episodes of 5 s); the paper ran "a few
thousand episodes" of its tuned Hand-coded policy (section 5.3.2)."""
BENCH_SEEDS = 4
"""Trials (seeds) per benchmark policy: a seed fixes the see phases, which move a policy's mean
by more than a second (docs/determinism.md), so a figure needs several."""
FULL_VISION = ("--server-arg", "visible_angle=360", "--server-arg", "quantize_step=0",
               "--server-arg", "quantize_step_l=0")
"""Section 5.1's simplification: 360-degree vision without the distance quantisation."""


@dataclass(frozen=True)
class Paper:
    """The paper's figure for a condition: a value, or a range (low, high), with its text."""

    text: str
    low: float | None = None
    high: float | None = None

    @property
    def value(self) -> float | None:
        """The number a measured mean is compared with (a range's middle)."""
        if self.low is None:
            return None
        return self.low if self.high is None else (self.low + self.high) / 2


@dataclass(frozen=True)
class Condition:
    """One configuration of the launcher and how many trials of it to run."""

    key: str                        # directory name under the experiment's folder
    label: str                      # legend and table row
    args: tuple[str, ...]           # ``python -m launch`` options (no --port/--run-dir/--seed)
    trials: int
    hours: float                    # simulated hours per trial
    paper: Paper | None = None
    benchmark: bool = False         # a fixed policy: its figure is the mean of all episodes
    frozen_from: str | None = None  # condition whose trial j lends its frozen keepers' weights
    frozen: tuple[int, ...] = ()    # keepers that play those weights without learning
    group: str = ""                 # table 1: the field size a row belongs to
    note: str = ""

    @property
    def keepers(self) -> int:
        return int(_opt(self.args, "--keepers", "3"))

    @property
    def takers(self) -> int:
        return int(_opt(self.args, "--takers", "2"))

    @property
    def processes(self) -> int:
        """Server, coach and players: what a trial keeps busy."""
        return 2 + self.keepers + self.takers


@dataclass(frozen=True)
class Experiment:
    name: str
    title: str
    section: str
    figure: str                     # how report draws it: curves, histogram, fields, grid
    conditions: tuple[Condition, ...]
    note: str = ""

    def condition(self, key: str) -> Condition:
        return next(c for c in self.conditions if c.key == key)


def _opt(args: tuple[str, ...], name: str, default: str) -> str:
    return args[args.index(name) + 1] if name in args else default


def _task(keepers: int = 3, takers: int = 2, field_m: float = 20, vision: tuple = ()) -> tuple:
    return ("--keepers", str(keepers), "--takers", str(takers), "--field", f"{field_m:g}", *vision)


def _bench(task: tuple, policy: str, paper: Paper | None, label: str, **kw) -> Condition:
    return Condition(f"bench-{policy}", label, (*task, "--keeper-policy", policy, "--no-learn"),
                     BENCH_SEEDS, BENCH_HOURS, paper, benchmark=True, **kw)


def _benches(task: tuple, papers: dict[str, Paper | None]) -> tuple[Condition, ...]:
    return tuple(_bench(task, p, paper, LABELS[p]) for p, paper in papers.items())


def _learn(key: str, label: str, task: tuple, trials: int, hours: float,
           paper: Paper | None = None, extra: tuple = (), **kw) -> Condition:
    return Condition(key, label, (*task, *extra), trials, hours, paper, **kw)


NO_FIGURE = Paper("figure only (no number in the text)")
LEARNED_12 = Paper("9.6-11.1 after 25 h", 9.6, 11.1)


def _experiments() -> list[Experiment]:
    t32 = _task()
    t32_full = _task(vision=FULL_VISION)
    t43_full = _task(4, 3, 30, FULL_VISION)
    t43 = _task(4, 3, 30)
    t54 = _task(5, 4, 30)
    bench12 = {"random": Paper("6.1", 6.1), "hold": Paper("4.9", 4.9),
               "handcoded": Paper("9.6 (tuned)", 9.6),
               "handcoded-untuned": Paper("8.2 (untuned)", 8.2)}
    out = [
        Experiment("fig9", "Episode lengths of the benchmark policies, 3v2 20 m, 360° vision",
                   "5.1", "histogram", _benches(t32_full, {
                       "random": Paper("5.5", 5.5), "hold": Paper("4.8", 4.8),
                       "handcoded": Paper("5.6", 5.6)}),
                   note="the paper's section 5.1 Hand-coded was an older decision-tree policy "
                        "(its footnote 8); ours is section 5.3.2's tuned one"),
        Experiment("fig10", "Learning with 360° noise-free vision, 3v2 20 m", "5.1", "curves",
                   (_learn("learned", "Sarsa", t32_full, 11, 25,
                           Paper("around 15 (text of 5.3.1)", 15.0)),
                    *_benches(t32_full, {"random": Paper("5.5", 5.5),
                                         "hold": Paper("4.8", 4.8),
                                         "handcoded": Paper("5.6", 5.6)})),
                   note="eleven runs as in the paper; 25 h each (the text gives no length for "
                        "Figure 10, 25 h is that of section 5.3.1's runs)"),
        Experiment("fig11", "Learning with 360° noise-free vision, 4v3 30 m", "5.1", "curves",
                   (_learn("learned", "Sarsa", t43_full, 6, 40, NO_FIGURE),
                    *_benches(t43_full, {"random": None, "hold": None, "handcoded": None})),
                   note="40 h per run ('still rising after 40 hours'); the text does not say how "
                        "many runs, 6 here"),
        Experiment("fig12", "Learning with 90° noisy vision, 3v2 20 m", "5.3.1", "curves",
                   (_learn("learned", "Sarsa", t32, 6, 25, LEARNED_12),
                    *_benches(t32, bench12))),
        Experiment("table1", "Hand-coded against learned on five field sizes", "5.3.3", "fields",
                   tuple(c for size, hand, learned in (
                       (30, 19.8, (18.2, 1.1)), (25, 15.4, (14.8, 0.3)), (20, 9.6, (10.4, 0.4)),
                       (15, 6.1, (7.4, 0.9)), (10, 2.7, (3.7, 0.4)))
                       for c in (
                           _learn(f"learned-{size}m", f"Learned {size} m", _task(field_m=size), 6,
                                  25, Paper(f"{learned[0]} ± {learned[1]} (1σ)", learned[0]),
                                  group=f"{size}"),
                           Condition(f"handcoded-{size}m", f"Hand-coded {size} m",
                                     (*_task(field_m=size), "--keeper-policy", "handcoded",
                                      "--no-learn"), BENCH_SEEDS, BENCH_HOURS,
                                     Paper(f"{hand}", hand), benchmark=True, group=f"{size}"))),
                   note="25 h per learning run, as in section 5.3.1 (the text gives no length "
                        "for Table 1)"),
        Experiment("handcoded-tuning", "The Hand-coded policy's α/β grid", "5.3.2", "grid",
                   tuple(Condition(f"a{a:g}-b{b:g}", f"α {a:g}, β {b:g}",
                                   (*t32, "--keeper-policy", "handcoded", "--no-learn",
                                    f"--keeper-arg=--hand-alpha={a:g}",
                                    f"--keeper-arg=--hand-beta={b:g}"),
                                   2, 1.0, Paper("9.6 (best)", 9.6) if (a, b) == (4, 90) else
                                   Paper("8.2 (initial guess)", 8.2) if (a, b) == (3, 50)
                                   else None, benchmark=True)
                         for a in (2, 2.5, 3, 3.5, 4, 4.5) for b in (30, 50, 70, 90, 100)),
                   note="30 combinations (the paper: 'about 30', α 2-4.5, β 30-100, best "
                        "α 4, β 90); 2 seeds of 1 h each"),
        Experiment("fig14a", "Learning with the Hand-coded policy's 5 state variables", "5.3.4",
                   "curves",
                   (_learn("five", "5 variables", t32, 6, 25,
                           Paper("very similar to Figure 12 (9.6-11.1)", 9.6, 11.1),
                           ("--keeper-arg=--state-vars=five",)),)),
        Experiment("fig14b", "Learning with 13 plus 2 relevant or 2 random variables", "5.3.4",
                   "curves",
                   (_learn("plus-angles", "13 + 2 angles", t32, 3, 25,
                           Paper("like Figure 12 (9.6-11.1)", 9.6, 11.1),
                           ("--keeper-arg=--state-vars=plus-angles",)),
                    _learn("plus-random", "13 + 2 random", t32, 3, 25,
                           Paper("two groups: like Figure 12, or very poor"),
                           ("--keeper-arg=--state-vars=plus-random",))),
                   note="the text says 'several learning runs for both', 3 each here"),
        Experiment("fig15", "Q-learning against Sarsa, 3v2 20 m", "5.3.5", "curves",
                   (_learn("qlearning", "Q-learning", t32, 5, 50,
                           Paper("best about as good as Sarsa; converges after 40-50 h"),
                           ("--learner", "qlearning")),
                    _learn("sarsa", "Sarsa", t32, 5, 50,
                           Paper("converges after 15-20 h")),),
                   note="50 h per run, the length Q-learning needs in the paper; 5 Sarsa runs "
                        "beside its 5 Q-learning ones"),
        Experiment("fig16a", "Learning 4v3 with 90° noisy vision, 30 m", "5.3.6", "curves",
                   (_learn("learned", "Sarsa", t43, 3, 40,
                           Paper("above all benchmarks; learned in about 30 h")),
                    *_benches(t43, {"random": None, "hold": None, "handcoded": None})),
                   note="30 m: the region of the paper's other 4v3 task (Figure 11); section "
                        "5.3.6 names none. 'Several runs', 3 here, of 40 h"),
        Experiment("fig16b", "Learning 5v4 with 90° noisy vision, 30 m", "5.3.6", "curves",
                   (_learn("learned", "Sarsa", t54, 3, 80,
                           Paper("above all benchmarks; learned in about 70 h")),
                    *_benches(t54, {"random": None, "hold": None, "handcoded": None})),
                   note="the paper names no region for 5v4: 30 m, as for 4v3 (--launch-arg="
                        "--field=N overrides); 3 runs of 80 h"),
        Experiment("fig17", "1, 2 or 3 keepers learning beside pre-trained ones", "5.3.7",
                   "curves",
                   (_learn("learn-3", "3 learning", t32, 3, 25,
                           Paper("like 2 learning; all three alike in the long run")),
                    _learn("learn-2", "2 learning", t32, 3, 25,
                           Paper("like 3 learning"), frozen_from="learn-3", frozen=(1,)),
                    _learn("learn-1", "1 learning", t32, 3, 25,
                           Paper("peaks much sooner"), frozen_from="learn-3", frozen=(2, 3))),
                   note="the frozen keepers play the final weights of the matching '3 learning' "
                        "trial (so those run first); the learning keepers start from zero"),
    ]
    return out


EXPERIMENTS: dict[str, Experiment] = {e.name: e for e in _experiments()}
