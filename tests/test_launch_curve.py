"""curve.csv, the .kwy reader (also of a growing file), benchmark storage and the plot command."""

from __future__ import annotations

import json
import random
from pathlib import Path

import pytest

from launch import benchmarks
from launch.__main__ import main
from launch.curve import curve, read_curve_csv, write_curve_csv
from launch.kwy import KwyLog, read_kwy
from tests.shared import CONFORMANCE

REAL_KWY = CONFORMANCE / "keepaway_3v2_hand.kwy"
HEADER = "# Keepers: 3\n# Takers:  2\n# Region:  20 x 20\n#\n"


def write_kwy(path: Path, durations) -> None:
    lines, t = [HEADER], 0
    for i, d in enumerate(durations, 1):
        lines.append(f"{i}\t{t}\t{t + d}\t{d}\t{'ot'[i % 2]}\n")
        t += d
    path.write_text("".join(lines))


def test_reads_the_real_kwy():
    log = read_kwy(REAL_KWY)
    assert log.episodes == 10 and log.durations[:3].tolist() == [35, 104, 44]
    assert log.header == {"Keepers": "3", "Takers": "2", "Region": "20 x 20"}
    assert log.cycles == 721 and log.bad_lines == 0


def test_incremental_read_takes_only_complete_lines(tmp_path):
    f = tmp_path / "k.kwy"
    f.write_text(HEADER + "1\t0\t35\t35\to\n2\t35\t1")
    log = KwyLog(f)
    assert log.poll() == 1
    with open(f, "a") as out:
        out.write("39\t104\tt\ngarbage line\n")
    assert log.poll() == 1
    assert log.ends.tolist() == [35, 139] and log.bad_lines == 1
    assert log.mean_seconds(last=1) == pytest.approx(10.4)


def test_curve_is_a_sliding_mean_against_simulated_hours(tmp_path):
    d = [100] * 1000 + [200] * 1000 + [50] * 2000
    ep, hours, mean, w = curve(d)
    assert w == 1000 and ep[0] == 1000
    assert mean[0] == pytest.approx(10.0) and mean[-1] == pytest.approx(5.0)
    i = list(ep).index(2000)
    assert mean[i] == pytest.approx(20.0) and hours[i] == pytest.approx(300000 * 0.1 / 3600)
    short = curve([10, 20, 30, 40, 50, 60, 70, 80])
    assert short[3] == 2 and short[2][-1] == pytest.approx(7.5)
    log_path = tmp_path / "keepaway.kwy"
    write_kwy(log_path, d)
    rows = write_curve_csv(read_kwy(log_path), tmp_path / "curve.csv")
    h, m = read_curve_csv(tmp_path / "curve.csv")
    assert rows == len(h) == len(ep) and m[-1] == pytest.approx(5.0)


def test_bench_store_and_plot(tmp_path):
    pytest.importorskip("matplotlib")
    rng = random.Random(3)
    runs = tmp_path / "runs"
    key = benchmarks.bench_key(3, 2, 20, "handcoded", True)
    for policy, mean in (("random", 60), ("hold", 49), ("handcoded", 96)):
        rd = runs / "benchmarks" / key / policy
        rd.mkdir(parents=True)
        d = [max(1, int(rng.gauss(mean, 20))) for _ in range(300)]
        write_kwy(rd / "keepaway.kwy", d)
        fig = benchmarks.summarize(d)
        fig["run_dir"] = str(rd)
        benchmarks.store(runs, key, policy, fig)
    stored = json.loads(benchmarks.bench_file(runs, key).read_text())
    assert set(stored) == {"random", "hold", "handcoded"}
    assert stored["hold"]["mean_s"] == pytest.approx(4.9, abs=0.4) and stored["hold"]["ci95_s"] > 0
    trials = []
    for t in range(2):
        rd = runs / f"trial-{t}"
        rd.mkdir()
        (rd / "config.toml").write_text('[run]\nkeepers = 3\ntakers = 2\nfield = 20.0\n'
                                        'taker_policy = "handcoded"\nsynch = true\n')
        write_kwy(rd / "keepaway.kwy", [60 + i // 50 for i in range(3000)])
        trials.append(str(rd))
    assert benchmarks.key_of_run(Path(trials[0])) == key
    assert main(["plot", *trials]) == 0
    for name in ("curves.png", "histogram.png"):
        assert (runs / name).stat().st_size > 10_000


def test_plot_refuses_a_directory_without_kwy(tmp_path, capsys):
    assert main(["plot", str(tmp_path)]) == 2
    assert "no keepaway.kwy" in capsys.readouterr().err


def test_benchmark_interval_comes_from_the_spread_of_seed_means():
    """Runs of one policy with different seeds (so different see phases): the figure is the
    mean of their means, its 95 % interval Student's t over their spread, not the (much
    narrower) pooled episode-to-episode interval."""
    runs = [[50] * 200, [60] * 200, [70] * 200]  # means 5, 6 and 7 s, no spread inside a run
    fig = benchmarks.summarize_seeds(runs)
    assert fig["mean_s"] == pytest.approx(6.0) and fig["seeds"] == 3 and fig["episodes"] == 600
    assert fig["ci95_s"] == pytest.approx(4.303 * 1.0 / 3 ** 0.5, abs=1e-3)
    assert fig["seed_means_s"] == [5.0, 6.0, 7.0]
    one = benchmarks.summarize_seeds([[50, 70] * 100])
    assert one["seeds"] == 1 and one["mean_s"] == pytest.approx(6.0) and one["ci95_s"] > 0
