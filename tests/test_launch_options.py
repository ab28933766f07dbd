"""The launcher's command line: policies, frozen keepers, and the keeper command lines they give."""

from __future__ import annotations

from pathlib import Path

import pytest

from launch import commands
from launch.__main__ import run_parser
from launch.options import finish


def _args(*argv: str):
    return finish(run_parser().parse_args(["--run-dir", "/tmp/x", "--seed", "1", *argv]))


def test_every_keeper_policy_and_user_classes_are_accepted():
    for name in ("learned", "handcoded", "handcoded-untuned", "hold", "random", "mypkg.mod:MyPolicy"):
        assert _args("--keeper-policy", name).keeper_policy == name
    with pytest.raises(SystemExit):
        run_parser().parse_args(["--keeper-policy", "nonsense"])


def test_frozen_keepers_do_not_learn_while_the_others_do():
    a = _args("--freeze-keepers", "1,3", "--load-weights", "/tmp/w")
    argv = {u: commands.keeper_argv(a, Path("/tmp/x"), u) for u in (1, 2, 3)}
    assert "--no-learn" in argv[1] and "--no-learn" in argv[3]
    assert "--learn" in argv[2] and "--no-learn" not in argv[2]


def test_freezing_needs_weights_and_existing_keepers():
    with pytest.raises(SystemExit, match="load-weights"):
        _args("--freeze-keepers", "1")
    with pytest.raises(SystemExit, match="beyond"):
        _args("--freeze-keepers", "4", "--load-weights", "/tmp/w")
    with pytest.raises(SystemExit):
        run_parser().parse_args(["--freeze-keepers", "a,b"])


def test_runs_with_adjacent_seeds_share_no_process_seed(tmp_path):
    from launch.commands import coach_argv, keeper_argv, taker_argv

    def seeds(base):
        a = _args("--seed", str(base))
        argvs = [coach_argv(a, tmp_path)] + [keeper_argv(a, tmp_path, u) for u in (1, 2, 3)] \
            + [taker_argv(a, u) for u in (1, 2)]
        return [int(v[v.index("--seed") + 1]) for v in argvs]

    s41, s42 = seeds(41), seeds(42)
    assert len(set(s41)) == 6 and not set(s41) & set(s42)
    assert seeds(41) == s41                                   # still reproducible


def test_server_args_reach_the_server(tmp_path):
    """--server-arg takes server:: (or bare) and player:: parameters, after the launcher's."""
    argv = commands.server_argv(_args("--server-arg", "server::synch_offset=60",
                                      "--server-arg", "kick_rand=0",
                                      "--server-arg", "player::player_types=7"), tmp_path)
    assert "server::synch_offset=60" in argv and "server::synch_offset=80" not in argv
    assert "server::kick_rand=0" in argv and "player::player_types=7" in argv


def test_think_timeout_reaches_the_server_and_missed_cycles_are_reported(tmp_path):
    """--think-timeout is passed to the server (rcssserver's 1.25 s by default, a bad value
    refused); at the end a run counts the missed cycles its server logged, the first one's
    time included, because from that cycle on the seed no longer fixes the game."""
    from launch.run import missed_cycles

    argv = commands.server_argv(_args(), tmp_path)
    assert argv[argv.index("--think-timeout") + 1] == "1.25"
    argv = commands.server_argv(_args("--think-timeout", "10"), tmp_path)
    assert argv[argv.index("--think-timeout") + 1] == "10"
    for bad in ("0", "-1", "inf", "nan"):
        with pytest.raises(SystemExit, match="positive"):
            _args("--think-timeout", bad)
    log = tmp_path / "server.log"
    assert missed_cycles(log) == (0, None)  # no log yet
    log.write_text("Simulator Random Seed: 1\n"
                   "Someone missed a cycle (keepers 2) at time 1234\n"
                   "A player disconnected : (keepers 2)\n"
                   "Someone missed a cycle (keepers 2, takers 1) at time 1235\n")
    assert missed_cycles(log) == (2, 1234)


def test_taker_args_reach_every_taker_and_the_config(tmp_path):
    """--taker-arg is to the takers what --keeper-arg is to the keepers (e.g. their protocol
    version), and config.toml records it so that evaluate replays the same takers."""
    from launch.options import config_dict

    a = _args("--taker-arg=--version=9", "--keeper-arg=--version=9")
    for u in (1, 2):
        argv = commands.taker_argv(a, u)
        assert argv[-1] == "--version=9" and argv.count("--version=9") == 1
    assert commands.keeper_argv(a, tmp_path, 1)[-1] == "--version=9"
    assert "--version=9" not in commands.taker_argv(_args("--keeper-arg=--version=9"), 1)
    assert config_dict(a, {})["run"]["taker_arg"] == ["--version=9"]
    from types import SimpleNamespace

    from launch import evaluate
    how = SimpleNamespace(episodes=10, port=7000, think_timeout=10.0)
    replay = evaluate._argv(config_dict(a, {})["run"], [], how, 1, tmp_path, "hold", None)
    assert "--taker-arg=--version=9" in replay
    assert _args(*replay).taker_arg == ["--version=9"]


def test_say_reaches_every_player_the_config_and_the_benchmark_key(tmp_path):
    """--say on is given to keepers and takers (off gives them nothing: the same command lines
    as before the option), recorded in config.toml, replayed by evaluate and named in the
    benchmark key."""
    from types import SimpleNamespace

    from launch import benchmarks, evaluate
    from launch.options import config_dict

    on, off = _args("--say", "on", "--keeper-policy", "hold"), _args("--keeper-policy", "hold")
    for u in (1, 2):
        assert commands.taker_argv(on, u)[-2:] == ["--say", "on"]
        assert "--say" not in commands.taker_argv(off, u)
    assert commands.keeper_argv(on, tmp_path, 1)[-2:] == ["--say", "on"]
    assert "--say" not in commands.keeper_argv(off, tmp_path, 1)
    run = config_dict(on, {})["run"]
    assert run["say"] == "on" and config_dict(off, {})["run"]["say"] == "off"
    how = SimpleNamespace(episodes=10, port=7000, think_timeout=10.0)
    assert _args(*evaluate._argv(run, [], how, 1, tmp_path, "hold", None)).say == "on"
    assert benchmarks.bench_key(3, 2, 20, "handcoded", True, "2005", "on").endswith("-2005-say")
    assert benchmarks.bench_key(3, 2, 20, "handcoded", True, "2005").endswith("-2005")
