"""The learned keeper policy: options, weights file life cycle, exit on SIGTERM."""

import argparse
import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from player.learning.state import state_vars
from player.learning.weights import read_config
from player.policies.base import KeeperPolicy
from player.policies.learned import LearnedPolicy, add_arguments

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse(*argv, weights=None, learn=True, keepers=3, takers=2):
    p = argparse.ArgumentParser()
    add_arguments(p)
    args = p.parse_args(list(argv))
    args.weights, args.learn, args.seed = weights, learn, 1
    args.keepers, args.takers, args.field = keepers, takers, 20.0
    return args


def random_state(rng, n=3, m=2):
    return state_vars(rng.uniform(-10, 10, (n, 2)), rng.uniform(-10, 10, (m, 2)))


def play(policy, rng, episodes, steps=4):
    for _ in range(episodes):
        policy.start_episode(random_state(rng), 3)
        for _ in range(steps):
            a = policy.step(1.0, random_state(rng), 3)
            assert 0 <= a < 3
        policy.end_episode(2.0)


def test_options_and_protocol():
    args = parse("--learner", "qlearning", "--alpha", "0.25", "--epsilon", "0.1", "--lambda", "0.5",
                 "--tile-widths", "code", "--memory-size", "65536", "--state-vars", "five",
                 "--save-every", "7")
    pol = LearnedPolicy.from_args(args, exit_hooks=False)
    assert isinstance(pol, KeeperPolicy)
    c = pol.agent.config
    assert (c.learner, c.alpha, c.epsilon, c.lam) == ("qlearning", 0.25, 0.1, 0.5)
    assert pol.agent.coder.n_vars == 5 and pol.agent.coder.table.size == 65536
    assert list(pol.agent.coder.widths) == [2, 4, 4, 10, 10] and pol.save_every == 7
    play(pol, np.random.default_rng(0), 2)                  # five is derived from the full state


def test_saves_every_n_episodes_and_on_close_then_reloads(tmp_path):
    path = str(tmp_path / "weights" / "keeper-1.npz")
    pol = LearnedPolicy.from_args(parse("--save-every", "3", weights=path), exit_hooks=False)
    rng = np.random.default_rng(1)
    play(pol, rng, 2)
    assert not os.path.exists(path)
    play(pol, rng, 1)
    assert read_config(path)["meta"]["keepers"] == 3
    play(pol, rng, 1)
    pol.close()
    again = LearnedPolicy.from_args(parse(weights=path), exit_hooks=False)
    assert again.agent.episodes == 4
    np.testing.assert_array_equal(again.agent.weights, pol.agent.weights)


def test_no_learn_evaluates_greedily_and_never_writes(tmp_path):
    path = str(tmp_path / "k.npz")
    pol = LearnedPolicy.from_args(parse(weights=path), exit_hooks=False)
    play(pol, np.random.default_rng(2), 3)
    pol.close()
    mtime = os.stat(path).st_mtime_ns
    frozen = LearnedPolicy.from_args(parse(weights=path, learn=False), exit_hooks=False)
    before = frozen.agent.weights.copy()
    play(frozen, np.random.default_rng(3), 3)
    frozen.close()
    np.testing.assert_array_equal(frozen.agent.weights, before)
    assert os.stat(path).st_mtime_ns == mtime


def test_mismatched_weights_file_exits_with_clear_message(tmp_path):
    path = str(tmp_path / "k.npz")
    pol = LearnedPolicy.from_args(parse(weights=path), exit_hooks=False)
    pol.close()
    with pytest.raises(SystemExit, match="(?s)another configuration.*state_vars"):
        LearnedPolicy.from_args(parse("--state-vars", "plus-angles", weights=path), exit_hooks=False)
    with pytest.raises(SystemExit, match="tile_widths"):
        LearnedPolicy.from_args(parse("--tile-widths", "code", weights=path), exit_hooks=False)


def test_bad_options_exit_cleanly():
    with pytest.raises(SystemExit, match="power of two"):
        LearnedPolicy.from_args(parse("--memory-size", "1000"), exit_hooks=False)
    with pytest.raises(SystemExit, match="paper"):
        LearnedPolicy.from_args(parse("--tile-widths", "code", keepers=2, takers=1),
                                exit_hooks=False)


KEEPER = textwrap.dedent("""
    import sys, time, numpy as np
    sys.path.insert(0, ".")
    from tests.test_learning_policy import parse, play
    from player.policies.learned import LearnedPolicy
    pol = LearnedPolicy.from_args(parse("--save-every", "1000", weights=sys.argv[1]))
    play(pol, np.random.default_rng(4), 5)
    print("ready", flush=True)
    time.sleep(30)
""")


def test_sigterm_saves_before_exit(tmp_path):
    path = str(tmp_path / "k.npz")
    proc = subprocess.Popen([sys.executable, "-c", KEEPER, path], cwd=ROOT, stdout=subprocess.PIPE,
                            start_new_session=True, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        assert not os.path.exists(path)
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=20) == 128 + signal.SIGTERM
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)
    pol = LearnedPolicy.from_args(parse(weights=path), exit_hooks=False)
    assert pol.agent.episodes == 5
