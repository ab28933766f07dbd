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
