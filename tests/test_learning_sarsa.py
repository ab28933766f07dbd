"""SMDP Sarsa(lambda) and Q-learning updates against hand computation (paper Figure 8)."""

import numpy as np
import pytest

from player.learning.sarsa import LearnerConfig, SmdpAgent

A, B = [0.5], [1.5]                 # two states in different tiles (1 tiling of width 1)


def make(learner="sarsa", lam=0.0, epsilon=0.0, alpha=0.5, seed=0, learning=True):
    return SmdpAgent([1.0], n_actions=2, tilings=1, seed=seed, learning=learning,
                     config=LearnerConfig(learner=learner, alpha=alpha, epsilon=epsilon, lam=lam))


def tile(agent, state, action):
    return int(agent.coder.tiles(state)[0, action])


def w(agent, state, action):
    return agent.weights[tile(agent, state, action)]


def set_w(agent, state, action, value):
    agent.weights[tile(agent, state, action)] = value


def test_sarsa_scripted_episode_by_hand():
    ag = make()
    set_w(ag, A, 0, 1.0)
    set_w(ag, B, 1, 2.0)
    assert ag.start_episode(A) == 0                      # Q(A) = [1, 0]
    assert ag.step(3, B) == 1                            # Q(B) = [0, 2]
    # delta = r - Q(A,0) + Q(B,1) = 3 - 1 + 2 = 4; w(A,0) += 0.5 * 4
    assert w(ag, A, 0) == 3.0
    assert ag.step(1, A) == 0                            # Q(A) = [3, 0]
    # delta = 1 - Q(B,1) + Q(A,0) = 1 - 2 + 3 = 2; w(B,1) += 0.5 * 2
    assert w(ag, B, 1) == 3.0
    ag.end_episode(2)
    # delta = 2 - Q(A,0) = -1 (terminal value 0); w(A,0) += 0.5 * -1
    assert w(ag, A, 0) == 2.5
    assert w(ag, A, 1) == 0.0 and w(ag, B, 0) == 0.0
    assert ag.episodes == 1 and ag.last_action == -1
    ag.end_episode(5)                                    # nothing pending: ignored
    assert w(ag, A, 0) == 2.5


def test_alpha_is_shared_among_active_tiles():
    ag = SmdpAgent([3.0] * 13, n_actions=3, config=LearnerConfig(epsilon=0.0), seed=1)
    s = np.linspace(1, 13, 13)
    a = ag.start_episode(s)
    ag.end_episode(10.0)
    # one full update moves Q by alpha * delta = 0.125 * 10, spread over 416 tiles
    assert ag.q_values(s)[a] == pytest.approx(1.25)
    assert np.count_nonzero(ag.weights) == 416


def test_tiles_sharing_a_slot_each_move_it():
    """A memory too small for the tiles: shared slots get one increment per tile (tiles2's loop)."""
    ag = SmdpAgent([3.0] * 13, n_actions=3, config=LearnerConfig(epsilon=0.0), seed=1,
                   memory_size=64)
    s = np.linspace(1, 13, 13)
    a = ag.start_episode(s)
    chosen = ag._band(ag.coder.tiles(s), a)
    assert len(np.unique(chosen)) < len(chosen)          # the memory overflowed: slots shared
    expected = np.zeros(64)
    for slot in chosen:                                  # the original's update, tile by tile
        expected[slot] += 0.125 / 416 * 10.0
    ag.end_episode(10.0)
    assert np.allclose(ag.weights, expected)


@pytest.mark.parametrize("learner", ["sarsa", "qlearning"])
def test_exploring_episode_by_hand(learner):
    """Random actions (epsilon = 1): Sarsa bootstraps on Q(s',a'), Q-learning on max Q(s')."""
    ag = make(learner, epsilon=1.0, seed=5)
    set_w(ag, B, 0, 4.0)
    set_w(ag, B, 1, 1.0)
    script = [(None, A), (2, B), (3, A), (1, B)]
    ref = {}                                                     # hand-maintained weights

    def q(s, a):
        return ref.get((s[0], a), 0.0) + {(1.5, 0): 4.0, (1.5, 1): 1.0}.get((s[0], a), 0.0)

    prev = None
    actions = []
    for r, s in script:
        a = ag.start_episode(s) if r is None else ag.step(r, s)
        actions.append(a)
        if prev is not None:
            ps, pa = prev
            target = q(s, a) if learner == "sarsa" else max(q(s, 0), q(s, 1))
            delta = r - q(ps, pa) + target
            ref[(ps[0], pa)] = ref.get((ps[0], pa), 0.0) + 0.5 * delta
        prev = (s, a)
    ag.end_episode(4)
    ps, pa = prev
    ref[(ps[0], pa)] = ref.get((ps[0], pa), 0.0) + 0.5 * (4 - q(ps, pa))
    for s in (A, B):
        for a in (0, 1):
            assert w(ag, s, a) == pytest.approx(q(s, a)), (learner, actions)
    assert len(set(actions)) == 2                               # the script did explore


def test_replacing_traces_with_lambda():
    lam, alpha = 0.5, 0.5
    ag = make(lam=lam, alpha=alpha)
    set_w(ag, A, 0, 1.0)
    set_w(ag, B, 1, 2.0)
    ag.start_episode(A)                                # e = {A0: 1}
    ag.step(3, B)                                      # delta 4: A0 += 2 -> 3; e = {A0: .5, B1: 1}
    assert w(ag, A, 0) == 3.0
    ag.step(1, A)                                      # a = 0 (Q(A) = [3, 0]); delta = 1 - 2 + 3 = 2
    assert w(ag, A, 0) == 3.0 + alpha * 2 * 0.5        # A0 trace 0.5
    assert w(ag, B, 1) == 2.0 + alpha * 2 * 1.0        # B1 trace 1
    # e decays to {A0: .25, B1: .5}; A's tiles are cleared, A0 set to 1: e = {B1: .5, A0: 1}
    q_a0 = w(ag, A, 0)
    ag.end_episode(0)                                  # delta = 0 - Q(A,0)
    assert w(ag, A, 0) == pytest.approx(q_a0 + alpha * -q_a0 * 1.0)
    assert w(ag, B, 1) == pytest.approx(3.0 + alpha * -q_a0 * 0.5)


@pytest.mark.parametrize("learner,a0_after", [("sarsa", 0.5 + 0.5 * 3 * 0.9),
                                               ("qlearning", 2.5)])
def test_exploratory_action_cuts_qlearning_traces(learner, a0_after):
    ag = make(learner, lam=0.9)
    set_w(ag, B, 0, 4.0)                               # greedy at B is 0
    scripted = iter([0, 1])
    ag._select = lambda q: next(scripted)              # force the exploratory choice B -> 1
    ag.start_episode(A)
    ag.step(1, B)
    # Sarsa: delta = 1 - 0 + Q(B,1) = 1; Q-learning: delta = 1 - 0 + max Q(B) = 5
    assert w(ag, A, 0) == pytest.approx(0.5 if learner == "sarsa" else 2.5)
    ag.end_episode(3)                                  # delta = 3 - Q(B,1) = 3
    assert w(ag, B, 1) == pytest.approx(1.5)
    # Sarsa keeps A0's decayed trace (0.9); Watkins's Q-learning cut it at the exploratory step
    assert w(ag, A, 0) == pytest.approx(a0_after)


def test_greedy_ties_and_no_exploration_when_not_learning():
    ag = make(epsilon=1.0, learning=False)
    set_w(ag, A, 1, 1.0)
    assert all(ag.start_episode(A) == 1 for _ in range(20))  # no exploration when evaluating
    ag.step(5, A)
    assert w(ag, A, 1) == 1.0                                # and no learning
    tie = make(seed=3)
    picks = {tie.start_episode(B) for _ in range(40)}
    assert picks == {0, 1}                                    # ties broken at random


def test_available_action_subset():
    ag = SmdpAgent([1.0], n_actions=3, tilings=1, config=LearnerConfig(epsilon=0.0), seed=0)
    ag.weights[ag.coder.tiles(A)[0, 2]] = 5.0
    assert ag.start_episode(A, n_actions=3) == 2
    assert ag.start_episode(A, n_actions=2) in (0, 1)


# ---------------------------------------------------------------- convergence on a known SMDP
# Two decision states.  In A, HOLD (0) ends the episode after 2 cycles; PASS (1) reaches B after
# 1 cycle.  In B, HOLD ends it after 3 cycles; PASS (when offered) after 0.  Undiscounted, as the
# keepers' SMDP: Q*(A) = [2, 1 + 3] = [2, 4], Q*(B) = [3, 0].


def _run_episode(agent, b_actions: int) -> None:
    if agent.start_episode(A) == 0:
        agent.end_episode(2.0)
        return
    a = agent.step(1.0, B, b_actions)
    agent.end_episode(3.0 if a == 0 else 0.0)


@pytest.mark.parametrize("learner", ["sarsa", "qlearning"])
def test_converges_to_the_hand_computed_values(learner):
    """One action in B: both learners' targets are fixed, so both reach Q* to the last bit of
    float64 precision (the error shrinks by 1 - alpha per visit)."""
    ag = make(learner, epsilon=0.2, alpha=0.5, seed=3)
    for _ in range(400):
        _run_episode(ag, b_actions=1)
    assert ag.q_values(A).tolist() == pytest.approx([2.0, 4.0], abs=1e-9)
    assert ag.q_values(B, 1).tolist() == pytest.approx([3.0], abs=1e-9)
    assert ag.episodes == 400


def test_qlearning_learns_the_greedy_values_while_exploring():
    """Two actions in B and epsilon 0.1: Q-learning's target is max_a Q(B, a) = 3, so
    Q(A, PASS) -> 1 + 3 = 4 exactly, whatever the exploration does."""
    ag = make("qlearning", epsilon=0.1, alpha=0.5, seed=5)
    for _ in range(2000):
        _run_episode(ag, b_actions=2)
    assert ag.q_values(A).tolist() == pytest.approx([2.0, 4.0], abs=1e-9)
    assert ag.q_values(B).tolist() == pytest.approx([3.0, 0.0], abs=1e-9)


def test_sarsa_learns_the_values_of_its_exploring_policy():
    """Sarsa's target is the action it takes next: with epsilon 0.1 (half of the random picks
    are PASS), Q(A, PASS) -> 1 + 0.95 * 3 + 0.05 * 0 = 3.85, not Q-learning's 4.  Averaged
    over the last episodes (alpha 0.05: the estimate jitters with the draws)."""
    ag = make("sarsa", epsilon=0.1, alpha=0.05, seed=7)
    samples = []
    for i in range(12000):
        _run_episode(ag, b_actions=2)
        if i >= 4000:
            samples.append(float(ag.q_values(A)[1]))
    assert float(np.mean(samples)) == pytest.approx(3.85, abs=0.03)
    assert ag.q_values(A)[0] == pytest.approx(2.0, abs=1e-9)
    assert ag.q_values(B).tolist() == pytest.approx([3.0, 0.0], abs=1e-9)
