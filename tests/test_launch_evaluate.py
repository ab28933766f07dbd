"""``python -m launch evaluate``: learned weights against the benchmarks on common seeds.

The statistics are checked on hand-made numbers; the command end to end on a short learning run
(weights of 5 episodes, evaluated over 2 seeds x 3 episodes against Always Hold), including
that the same seed gives the same game (what makes the comparison paired), that a rerun
resumes instead of playing again, and that runs of different tasks are refused."""

from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from launch import evaluate
from launch.kwy import read_kwy
from launch.ports import free_base_port

ROOT = Path(__file__).resolve().parent.parent


def test_paired_difference_and_verdicts():
    """A learner 0.5 s above a benchmark on every seed, while the seeds move both by a
    second: the paired interval is ~0 wide ('above'); a noisy one that straddles 0 is
    'level'; one below on every seed is 'below'."""
    bench = {1: 5.0, 2: 6.0, 3: 7.0}
    assert evaluate.paired({1: 5.5, 2: 6.5, 3: 7.5}, bench) == {
        "seeds": 3, "diff_s": 0.5, "ci95_s": 0.0, "verdict": "above"}
    noisy = evaluate.paired({1: 5.5, 2: 5.8, 3: 7.3}, bench)
    assert noisy["verdict"] == "level" and noisy["diff_s"] == pytest.approx(0.2, abs=1e-4)
    assert noisy["ci95_s"] == pytest.approx(4.303 * 0.13 ** 0.5 / 3 ** 0.5, abs=1e-3)
    assert evaluate.paired({1: 4.0, 2: 5.1, 3: 6.0}, bench)["verdict"] == "below"
    assert evaluate.paired({1: 4.0, 9: 5.0}, bench)["seeds"] == 1  # only common seeds count


def test_summary_and_table():
    means = {"a": {1: 6.0, 2: 7.0}, "b": {1: 6.4, 2: 7.2}, "hold": {1: 4.0, 2: 4.6}}
    r = evaluate.summarize(means, [1, 2], 300, ["a", "b"], ["hold"], {"keepers": 3})
    assert r["policies"]["a"]["mean_s"] == 6.5
    assert r["paired"]["a"]["hold"]["diff_s"] == pytest.approx(2.2)
    assert r["paired"]["mean of the learners"]["hold"]["diff_s"] == pytest.approx(2.35)
    text = evaluate.table(r)
    assert "| Always Hold | 4.30 ±" in text and "| mean of the learners | +2.35 ±" in text
    assert "2 seeds x 300 episodes" in text


def _launch(*args: str, timeout: float) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "launch", *args], cwd=ROOT, timeout=timeout,
                          capture_output=True, text=True, start_new_session=True)


@pytest.mark.timeout(240)
def test_evaluate_end_to_end(tmp_path):
    run = tmp_path / "learner"
    r = _launch("--episodes", "5", "--seed", "3", "--port", str(free_base_port()),
                "--run-dir", str(run), "--quiet", timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    weights = {f.name: f.read_bytes() for f in (run / "weights").glob("keeper-*.w")}
    out = tmp_path / "eval"
    args = ["evaluate", str(run), "--seeds", "2", "--episodes", "3", "--against", "hold",
            "--out", str(out), "--port", str(free_base_port())]
    r = _launch(*args, timeout=180)
    assert r.returncode == 0, r.stderr[-2000:]
    res = json.loads((out / "evaluation.json").read_text())
    assert res["seeds"] == [500, 501] and set(res["policies"]) == {"learner", "hold"}
    for label in ("learner", "hold"):
        for seed in (500, 501):
            d = out / label / f"seed-{seed}"
            assert read_kwy(d / "keepaway.kwy").episodes >= 3
            cfg = (d / "config.toml").read_text()
            assert "learn = false" in cfg and f"seed = {seed}" in cfg
    assert "--no-learn" in (out / "learner" / "seed-500" / "config.toml").read_text()
    assert res["paired"]["learner"]["hold"]["seeds"] == 2
    rec = tomllib.loads((out / "learner" / "seed-500" / "config.toml").read_text())["run"]
    assert rec["load_weights"] == str(run / "weights")  # the learner played the run's weights
    for i in (1, 2, 3):
        w = f"keeper-{i}.w"
        assert (out / "learner" / "seed-500" / "weights" / w).read_bytes() == weights[w]
        assert (run / "weights" / w).read_bytes() == weights[w]  # the run is left as it was
    assert "| learner |" in (out / "evaluation.md").read_text()
    from launch import plots
    assert (out / "evaluation.png").exists() == plots.have_matplotlib()

    # the same seed, the same game: Always Hold once more on seed 500 in another directory
    again = tmp_path / "again"
    r = _launch("--keeper-policy", "hold", "--no-learn", "--episodes", "3", "--seed", "500",
                "--port", str(free_base_port()), "--run-dir", str(again), "--quiet", timeout=60)
    assert r.returncode == 0, r.stderr[-2000:]
    first = read_kwy(out / "hold" / "seed-500" / "keepaway.kwy").durations[:3]
    assert list(read_kwy(again / "keepaway.kwy").durations[:3]) == list(first)

    # a rerun reads what is there and plays nothing
    before = (out / "hold" / "seed-501" / "keepaway.kwy").stat().st_mtime_ns
    r = _launch(*args, timeout=60)
    assert r.returncode == 0 and json.loads((out / "evaluation.json").read_text()) == res
    assert (out / "hold" / "seed-501" / "keepaway.kwy").stat().st_mtime_ns == before


def test_runs_of_different_tasks_are_refused(tmp_path, capsys):
    for name, field in (("a", 20.0), ("b", 25.0)):
        d = tmp_path / name
        (d / "weights").mkdir(parents=True)
        (d / "weights" / "keeper-1.w").write_bytes(b"x")
        (d / "config.toml").write_text(
            f'[run]\nkeepers = 3\ntakers = 2\nfield = {field}\nkeeper_policy = "learned"\n'
            'taker_policy = "handcoded"\nsynch = true\n')
    with pytest.raises(SystemExit, match="differ in field"):
        evaluate.main([str(tmp_path / "a"), str(tmp_path / "b"), "--out", str(tmp_path / "o")])
    (tmp_path / "c").mkdir()
    with pytest.raises(SystemExit, match="no readable config.toml"):
        evaluate.main([str(tmp_path / "c")])


def test_a_measurement_uses_its_first_episodes_and_is_played_only_when_needed(tmp_path):
    """The launcher may log an episode or two more while it stops: only the first N count
    (so the figure depends on the seed alone).  A seed is played again when it holds fewer
    than N episodes or was recorded with another configuration (other weights, say); cycles
    the server missed within the measured episodes are counted, those after them are not."""
    d = tmp_path / "seed-1"
    d.mkdir()
    rows = "".join(f"{i}\t{100 * i}\t{100 * i + c}\t{c}\tt\n"
                   for i, c in enumerate((50, 70, 90, 11), 1))
    (d / "keepaway.kwy").write_text("# Keepers: 3\n" + rows)
    (d / "config.toml").write_text('[run]\nseed = 1\nload_weights = "w1"\n')
    (d / "server.log").write_text("Someone missed a cycle (keepers 2) at time 250\n"
                                  "Someone missed a cycle (keepers 2) at time 395\n")
    played = []
    m, n, missed = evaluate._measure(d, 3, {"seed": 1, "load_weights": "w1"},
                                     lambda: played.append(1))
    assert (m, n, missed) == (pytest.approx(7.0), 3, 1) and not played

    def play():  # the old log is gone; this run records 5 episodes and the new weights
        assert not (d / "keepaway.kwy").exists()
        played.append(1)
        (d / "keepaway.kwy").write_text("# Keepers: 3\n" + rows + "5\t500\t530\t30\to\n")
        (d / "config.toml").write_text('[run]\nseed = 1\nload_weights = "w2"\n')

    m, n, _ = evaluate._measure(d, 3, {"seed": 1, "load_weights": "w2"}, play)  # other weights
    assert played == [1] and m == pytest.approx(7.0)
    m, n, _ = evaluate._measure(d, 5, {"seed": 1, "load_weights": "w2"}, play)  # reused
    assert played == [1] and (m, n) == (pytest.approx((50 + 70 + 90 + 11 + 30) / 50), 5)
    m, n, _ = evaluate._measure(d, 6, {"seed": 1, "load_weights": "w2"}, play)  # too short
    assert played == [1, 1] and n == 5  # played again; still short, reported as 5


def test_labels_json_round_trip_and_the_end_of_run_count(tmp_path):
    """A run named like a benchmark, or like another run, is labelled by its whole path; a
    result read back from evaluation.json gives the same table (seed means are a list, NaN is
    null); the launcher counts only cycles missed before the last logged episode ended."""
    from launch.run import missed_cycles

    a, b = tmp_path / "x" / "hold", tmp_path / "y" / "s1"
    assert evaluate.labels([a, b]) == [str(a.resolve()), "s1"]
    assert evaluate.labels([tmp_path / "x" / "s1", b])[0].endswith("x/s1")
    with pytest.raises(SystemExit, match="twice"):
        evaluate.labels([b, b])
    means = {"s1": {1: 6.0, 2: 7.0}, "hold": {1: 4.0}}
    r = evaluate.summarize(means, [1, 2], 300, ["s1"], ["hold"], {})
    assert r["policies"]["hold"]["seed_means_s"] == [4.0, None]
    back = json.loads(json.dumps(evaluate._json(r)))
    assert back["policies"]["hold"]["ci95_s"] is None
    assert evaluate.table(back) == evaluate.table(r) and "| 4.00 - |" in evaluate.table(r)
    assert not evaluate.summarize(means, [1, 2], 300, ["s1"], [], {})["paired"]
    log = tmp_path / "server.log"
    log.write_text("Someone missed a cycle (keepers 2) at time 90\n"
                   "Someone missed a cycle (takers 1) at time 120\n")
    assert missed_cycles(log, until=100) == (1, 90) and missed_cycles(log) == (2, 90)
