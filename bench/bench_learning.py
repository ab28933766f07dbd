"""Learning benchmark: microseconds per RLstep for 3v2 (3 actions x 416 tiles), target <= 40 us.

States come from random 3v2 layouts in a 20 m x 20 m region (player.learning.state), so tile
usage resembles a real run. Figures: RLstep for Sarsa (lambda 0 and 0.5) and Q-learning, with the
tile memo warm (the steady state of a long run) and cold (every state new to a fresh agent),
state_vars, a weights save and load, and the collision rate of the default 2^20 memory after the
states of a long run.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from player.learning.sarsa import LearnerConfig, SmdpAgent  # noqa: E402
from player.learning.state import state_vars, tile_widths  # noqa: E402
from player.learning.weights import load_weights, save_weights  # noqa: E402

TARGET_US = 40.0


def layouts(rng, count, half=10.0):
    keepers = rng.uniform(-half, half, (count, 3, 2))
    takers = rng.uniform(-half, half, (count, 2, 2))
    return keepers, takers


def make_states(rng, count):
    k, t = layouts(rng, count)
    return [state_vars(k[i], t[i]) for i in range(count)]


def run_steps(agent, states, episode_len=10):
    """Drive the agent like a keeper would: episodes of episode_len decisions.

    Returns (CPU us, wall us) per decision: CPU time is the figure that holds on a shared
    machine; wall time only when the machine is otherwise idle."""
    c0, t0 = time.process_time(), time.perf_counter()
    n = 0
    for i in range(0, len(states) - episode_len, episode_len):
        agent.start_episode(states[i], 3)
        for s in states[i + 1:i + episode_len]:
            agent.step(1.0, s, 3)
        agent.end_episode(2.0)
        n += episode_len
    return (time.process_time() - c0) / n * 1e6, (time.perf_counter() - t0) / n * 1e6


def main() -> None:
    rng = np.random.default_rng(0)
    widths = tile_widths(3, 2)
    n_states = 10_000
    c0 = time.process_time()
    states = make_states(rng, n_states)
    sv_us = (time.process_time() - c0) / n_states * 1e6
    print(f"state_vars 3v2 (13 variables):            {sv_us:6.1f} us/call (CPU)")

    results = {}
    for label, cfg in [("sarsa  lambda=0  ", LearnerConfig()),
                       ("sarsa  lambda=0.5", LearnerConfig(lam=0.5)),
                       ("qlearn lambda=0  ", LearnerConfig(learner="qlearning"))]:
        agent = SmdpAgent(widths, 3, cfg, seed=1)
        cold, _ = run_steps(agent, states)
        warm, wall = min(run_steps(agent, states) for _ in range(2))
        results[label] = warm
        print(f"RLstep {label} 3v2 (3 x 416 tiles): warm {warm:6.1f} us CPU ({wall:6.1f} us wall), "
              f"first pass {cold:6.1f} us CPU")

    agent = SmdpAgent(widths, 3, LearnerConfig(), seed=2)
    for _ in range(3):                                   # the states of a ~long run
        run_steps(agent, make_states(rng, 20_000))
    st = agent.coder.table.stats()
    print(f"tiles stored {st.stored} of {st.memory} slots (load {st.load:.2%}), displaced by "
          f"collisions {st.displaced} (collision rate {st.collision_rate:.3%}), shared weights 0")
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "keeper-1.npz")
        t0 = time.perf_counter()
        save_weights(path, agent)
        save_ms = (time.perf_counter() - t0) * 1e3
        t0 = time.perf_counter()
        load_weights(path, SmdpAgent(widths, 3))
        load_ms = (time.perf_counter() - t0) * 1e3
        print(f"weights file {os.path.getsize(path) / 1e3:.0f} kB: save {save_ms:.1f} ms "
              f"(incl. fsync), load {load_ms:.1f} ms")
    worst = results["sarsa  lambda=0  "]
    print(f"RESULT RLstep sarsa 3v2 warm {worst:.1f} us CPU (target <= {TARGET_US:.0f} us): "
          f"{'OK' if worst <= TARGET_US else 'OVER TARGET'}")


if __name__ == "__main__":
    main()
