"""Role assignment by the Hungarian method, with hysteresis (no simulator)."""

import itertools

import numpy as np
import pytest

from strategy.roles import assign_roles


def test_hungarian_assignment_is_the_cheapest():
    rng = np.random.default_rng(4)
    for _ in range(20):
        costs = rng.uniform(0.0, 5.0, size=(4, 5)).tolist()
        choice = assign_roles(costs, [None] * 4, 0.0)
        total = sum(costs[i][j] for i, j in enumerate(choice))
        brute = min(sum(costs[i][p[i]] for i in range(4))
                    for p in itertools.permutations(range(5), 4))
        assert total == pytest.approx(brute, abs=1e-12)
        assert len(set(choice)) == 4
    # a hand example: robot 0 near slot 1, robot 1 near slot 0
    assert assign_roles([[3.0, 0.5], [0.4, 2.0]], [None, None], 0.0) == [1, 0]


def test_assignment_hysteresis_keeps_roles_under_small_changes():
    current = [0, 1, 2]
    base = [[1.0, 1.2, 3.0], [1.1, 1.0, 2.5], [2.0, 2.2, 1.0]]
    rng = np.random.default_rng(5)
    flips_without = 0
    for _ in range(200):
        noisy = [[c + rng.normal(0.0, 0.15) for c in row] for row in base]
        assert assign_roles(noisy, current, 0.6) == current
        flips_without += assign_roles(noisy, current, 0.0) != current
    assert flips_without > 20  # without hysteresis the same noise does flip roles
    # a clear improvement still switches
    assert assign_roles([[3.0, 0.5, 3.0], [0.5, 3.0, 3.0], [3.0, 3.0, 1.0]], current,
                        0.6) == [1, 0, 2]
