"""POMCP's conventions: untried actions first, one node per simulation, the order and
number of draws, tree rebuilt per decision, refusals, beliefs and the particle mode."""

from __future__ import annotations

import numpy as np
import pytest
from famsec_pomcp import POMCPSolver
from famsec_pomcp.beliefs import ParticleTracker, TabularTracker
from famsec_pomcp.generic import GenericPolicy

import famsec_core
from famsec_core.errors import FamsecError, ParameterError

#: Tiger's actions (task "tiger"): listen, open the left door, open the right door.
LISTEN, OPEN_LEFT, OPEN_RIGHT = 0, 1, 2


def tiger(**params):
    return famsec_core.create("task", "tiger", **params)


def _advanced(seed, n):
    rng = np.random.default_rng(seed)
    rng.random(n)
    return rng


@pytest.mark.parametrize("backend", ["compiled", "python"])
@pytest.mark.parametrize(("depth", "per_simulation"), [(1, 3), (2, 5)])
def test_draws_per_simulation(backend, depth, per_simulation):
    """Tiger never ends: depth 1 draws the root, the transition and the observation (3);
    depth 2 then either steps again in the tree (transition, observation) or rolls out one
    step (action, transition): 5 either way."""
    policy = POMCPSolver(depth=depth, iterations=37, exploration=110.0,
                         backend=backend).solve(tiger(), 0)
    rng = np.random.default_rng(5)
    policy.act(None, rng)
    assert rng.random() == _advanced(5, 37 * per_simulation).random()
    assert policy.last_decision()["steps"] == 37 * depth


@pytest.mark.parametrize("backend", ["compiled", "python"])
def test_untried_actions_first_and_one_node_per_simulation(backend):
    task = tiger()
    for iterations, visits in ((1, (1, 0, 0)), (2, (1, 1, 0)), (3, (1, 1, 1))):
        p = POMCPSolver(depth=1, iterations=iterations, exploration=0.0,
                        backend=backend).solve(task, 0)
        p.act(None, np.random.default_rng(0))
        d = p.last_decision()
        assert d["visits"] == visits
        assert d["tree_size"] == 1 + iterations  # each (a, o) child new at depth 1
        assert d["entropy"] == pytest.approx(np.log(2))
    # depth 1: the root and at most its 3 x 2 children, however many simulations
    p = POMCPSolver(depth=1, iterations=500, exploration=110.0, backend=backend).solve(task, 0)
    p.act(None, np.random.default_rng(0))
    assert p.last_decision()["tree_size"] == 7
    assert sum(p.last_decision()["visits"]) == 500


def test_the_tree_is_rebuilt_at_each_decision_and_the_belief_follows_the_observations():
    task = tiger()
    policy = POMCPSolver(depth=1, iterations=300, exploration=110.0).solve(task, 0)
    rng = np.random.default_rng(1)
    assert policy.act(None, rng) == LISTEN
    assert policy.belief().tolist() == [0.5, 0.5]
    policy.act("hear-left", rng)  # updated with the previous action (listen)
    assert policy.belief() == pytest.approx([0.85, 0.15])
    assert sum(policy.last_decision()["visits"]) == 300
    policy.reset()
    policy.start(np.array([0.97, 0.03]))
    assert policy.act(None, rng) == 2  # open the right door: the tiger is on the left
    assert policy.belief().tolist() == [0.97, 0.03]


def test_fully_observed_tasks_search_from_the_state_on_both_paths():
    task = famsec_core.create("task", "vip-escort")
    compiled = POMCPSolver(depth=6, iterations=60, exploration=500.0)
    python = POMCPSolver(depth=6, iterations=60, exploration=500.0, backend="python")
    seq = np.random.SeedSequence(3)
    from famsec_core.engine import run_episode

    a = run_episode(task, compiled.solve(task, 0), seq, 0, 8, True)
    b = run_episode(task, python.solve(task, 0), seq, 0, 8, True)
    assert a == b
    batch = compiled.run_episodes(task, [seq], 8, True)[0]
    assert (batch.actions, batch.states, batch.decisions) == (a.actions, a.states,
                                                             a.decisions)


def test_particle_belief_approaches_the_exact_belief(tasks):
    task = tasks.pomdp(11, n_states=5, n_actions=2, n_obs=3, exported=False)
    exact_task = tasks.pomdp(11, n_states=5, n_actions=2, n_obs=3)
    mdp, model = exact_task.tabular(), exact_task.tabular_observations()
    exact = TabularTracker(exact_task, mdp, model)
    particles = ParticleTracker(task, 20_000)
    rng = np.random.default_rng(0)
    exact.start(("parity", 0), rng)
    particles.start(("parity", 0), rng)
    for action, obs in ((0, "o1"), (1, "o0"), (0, "o2")):
        exact.update(action, obs, rng)
        particles.update(action, obs, rng)
        counts = np.bincount([mdp.encode(p) for p in particles.particles], minlength=5)
        assert np.abs(counts / counts.sum() - exact.array()).max() < 0.02
    assert particles.deprived == 0


def test_tasks_without_a_model_run_the_python_path_with_particles(tasks):
    task = tasks.pomdp(3, exported=False)
    solver = POMCPSolver(depth=3, iterations=20, exploration=5.0, particles=200)
    assert solver.run_episodes(task, [np.random.SeedSequence(0)], 5, False) is None
    policy = solver.solve(task, 0)
    assert isinstance(policy, GenericPolicy) and isinstance(policy.tracker, ParticleTracker)
    record = tasks.episode(task, policy, np.random.SeedSequence(0), 0, 5)
    again = tasks.episode(task, solver.solve(task, 0), np.random.SeedSequence(0), 0, 5)
    assert record == again and record.steps >= 1


def test_bad_input_is_refused_before_any_work(tasks):
    with pytest.raises(ParameterError, match="iterations"):
        POMCPSolver(iterations=0)
    with pytest.raises(ParameterError, match="exploration"):
        POMCPSolver(exploration=-1.0)
    with pytest.raises(ParameterError, match="backend"):
        POMCPSolver(backend="gpu")
    solver = POMCPSolver(backend="compiled")
    task = tasks.pomdp(1, exported=False)
    assert not solver.supports(task)
    with pytest.raises(FamsecError, match="compiled backend"):
        solver.solve(task, 0)
    assert POMCPSolver().supports(tiger())
    assert famsec_core.create("solver", "pomcp").acts_on == "observation"


def test_opening_is_worse_than_listening_from_the_uniform_belief():
    policy = POMCPSolver(depth=3, iterations=2000, exploration=110.0).solve(tiger(), 0)
    assert policy.act(None, np.random.default_rng(2)) == LISTEN
    q = policy.last_decision()["q"]
    assert q[LISTEN] > q[OPEN_LEFT] + 30


def test_the_kit_passes_pomcp_on_tiger_and_the_escort_with_sensors():
    from famsec_core.testing import check_solver

    check_solver(POMCPSolver(depth=4, iterations=30, exploration=110.0), tiger(max_steps=8))
    escort = famsec_core.create("task", "vip-escort-sensors", max_steps=8)
    check_solver(POMCPSolver(depth=4, iterations=30, exploration=1000.0), escort)


def test_episodes_from_a_given_state_and_belief_agree_on_both_paths():
    task = famsec_core.create("task", "vip-escort-sensors", world_start="uniform")
    n = task.n_nodes
    belief = np.zeros(n)
    belief[[2, 6, 9]] = (0.5, 0.3, 0.2)
    begin = famsec_core.EpisodeStart((task.start, 10), steps=3, belief=belief)
    from famsec_core.engine import run_episode

    runs = []
    for backend in ("compiled", "python"):
        solver = POMCPSolver(depth=8, iterations=200, exploration=1000.0, backend=backend)
        runs.append(run_episode(task, solver.solve(task, 0), np.random.SeedSequence(2), 0,
                                12, True, solver=solver, begin=begin))
    assert runs[0] == runs[1]
    assert runs[0].beliefs[0] == tuple(belief.tolist())  # the first decision's, as given
    assert runs[0].steps <= 9
