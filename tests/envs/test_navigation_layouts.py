"""Design-of-experiments layouts and scenario suites."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import mentor_envs  # noqa: F401  (registers the ids)
from mentor_envs import SWARM_ROBOT, UGV, Layout, Scenario, ScenarioSuite, generate_layout, sample_start_goal
from mentor_envs.layouts import start_is_clear


def _gaps(rects):
    """Smallest gap between any two rectangles (negative when they overlap)."""
    best = np.inf
    for i in range(len(rects)):
        for j in range(i + 1, len(rects)):
            a, b = rects[i], rects[j]
            gx = max(a[0] - b[2], b[0] - a[2])
            gy = max(a[1] - b[3], b[1] - a[3])
            best = min(best, max(gx, gy))
    return best


@pytest.mark.parametrize("robot", [UGV, SWARM_ROBOT], ids=lambda r: r.name)
def test_lhs_layout_cells_gaps_and_counts(robot):
    counts = (6, 2, 2, 6)
    layout = generate_layout(np.random.default_rng(3), robot.arena_size, counts, robot.obstacle_size, robot.min_gap)
    rects = layout.obstacle_array
    assert len(rects) == sum(counts)
    assert _gaps(rects) >= robot.min_gap - 1e-12
    w = robot.arena_size
    assert rects[:, :2].min() >= robot.min_gap - 1e-12 and rects[:, 2:].max() <= w - robot.min_gap + 1e-12
    sizes = rects[:, 2:] - rects[:, :2]
    assert sizes.min() >= robot.obstacle_size[0] - 1e-12 and sizes.max() <= robot.obstacle_size[1] + 1e-12
    # Each obstacle lies inside one grid cell; the cells hold the requested counts.
    cell = (rects[:, 0] >= w / 2).astype(int) + 2 * (rects[:, 1] >= w / 2)
    same_cell = (((rects[:, 2] <= w / 2) | (rects[:, 0] >= w / 2)) & ((rects[:, 3] <= w / 2) | (rects[:, 1] >= w / 2)))
    assert same_cell.all()
    assert np.bincount(cell, minlength=4).tolist() == list(counts)


def test_lhs_stratifies_obstacle_sizes():
    # Latin hypercube: with n obstacles in one cell and no rejections, the n widths fall in n
    # different strata of the size range.
    rng = np.random.default_rng(0)
    lo, hi = 0.1, 0.2
    layout = generate_layout(rng, 100.0, (8, 0, 0, 0), (lo, hi), min_gap=0.01)
    widths = layout.obstacle_array[:, 2] - layout.obstacle_array[:, 0]
    strata = np.floor((widths - lo) / (hi - lo) * 8).astype(int)
    assert sorted(strata.tolist()) == list(range(8))


@pytest.mark.parametrize("robot", [UGV, SWARM_ROBOT], ids=lambda r: r.name)
def test_start_goal_pairs_clear_and_in_range(robot):
    layout = ScenarioSuite.builtin("train", robot).layouts[0]
    pairs = sample_start_goal(np.random.default_rng(5), layout, robot, robot.start_goal_distance, 50)
    lo, hi = robot.start_goal_distance
    for s in pairs:
        assert lo <= s.start_goal_distance <= hi
        assert layout.clearance(np.array(s.start[:2]))[0] > robot.circumradius
        assert layout.clearance(np.array(s.goal))[0] > robot.circumradius
        assert start_is_clear(layout, robot, s.start)


@pytest.mark.parametrize("robot,train_size", [(UGV, 80), (SWARM_ROBOT, 20)], ids=["ugv", "swarm"])
def test_builtin_suites_match_the_thesis(robot, train_size):
    train = ScenarioSuite.builtin("train", robot)
    unseen = ScenarioSuite.builtin("unseen", robot)
    assert len(train) == train_size and len(unseen) == 10
    assert all(lay.arena_size == (robot.arena_size,) * 2 for lay in train.layouts)
    assert unseen.layouts[0].arena_size == (robot.unseen_arena_size,) * 2
    assert unseen.layouts[0] not in train.layouts
    # A different arrangement: a different number of obstacles and smaller ones.
    assert len(unseen.layouts[0].obstacles) != len(train.layouts[0].obstacles)
    lo, hi = robot.start_goal_distance
    assert all(lo <= s.start_goal_distance <= hi for s in list(train) + list(unseen))


@pytest.mark.parametrize("robot,size,n_layouts", [(UGV, 80, 16), (SWARM_ROBOT, 40, 20)], ids=["ugv", "swarm"])
def test_validation_suite_is_new_layouts_of_the_training_designs(robot, size, n_layouts):
    train = ScenarioSuite.builtin("train", robot)
    validation = ScenarioSuite.builtin("validation", robot)
    assert validation.name == "validation" and len(validation) == size and len(validation.layouts) == n_layouts
    # The training arena, none of the training layouts, and the same designs: the
    # obstacle counts of the training layouts, cycled.
    assert all(lay.arena_size == (robot.arena_size,) * 2 for lay in validation.layouts)
    assert not set(validation.layouts) & set(train.layouts)
    unseen = set(ScenarioSuite.builtin("unseen", robot).layouts) | set(ScenarioSuite.builtin("unseen-large", robot).layouts)
    assert not set(validation.layouts) & unseen
    train_counts = [len(lay.obstacles) for lay in train.layouts[:8]]
    assert [len(lay.obstacles) for lay in validation.layouts[:8]] == train_counts
    lo, hi = robot.start_goal_distance
    assert all(lo <= s.start_goal_distance <= hi for s in validation)


@pytest.mark.parametrize("robot,size,n_layouts", [(UGV, 800, 152), (SWARM_ROBOT, 200, 100)], ids=["ugv", "swarm"])
def test_large_training_suite_is_the_training_suite_then_many_new_layouts_of_its_designs(robot, size, n_layouts):
    train = ScenarioSuite.builtin("train", robot)
    large = ScenarioSuite.builtin("train-large", robot)
    assert large.name == "train-large" and len(large) == size and len(large.layouts) == n_layouts
    assert list(large)[: len(train)] == list(train)
    new = large.layouts[len(train.layouts):]
    assert all(lay.arena_size == (robot.arena_size,) * 2 for lay in new)
    held_out = {lay for name in ("validation", "unseen", "unseen-large")
                for lay in ScenarioSuite.builtin(name, robot).layouts}
    assert not set(new) & (set(train.layouts) | held_out)
    assert len(set(new)) == len(new)
    train_counts = [len(lay.obstacles) for lay in train.layouts[:8]]
    assert [len(lay.obstacles) for lay in new[:8]] == train_counts


def test_builtin_suites_are_deterministic():
    a = ScenarioSuite.builtin("train", UGV).to_dict()
    from mentor_envs.layouts import _builtin

    _builtin.cache_clear()
    assert ScenarioSuite.builtin("train", UGV).to_dict() == a
    assert ScenarioSuite.generate(UGV, 2, 3, seed=7).to_dict() == ScenarioSuite.generate(UGV, 2, 3, seed=7).to_dict()
    assert ScenarioSuite.generate(UGV, 2, 3, seed=7).to_dict() != ScenarioSuite.generate(UGV, 2, 3, seed=8).to_dict()


def test_a_robot_variant_with_the_same_name_meets_the_same_builtin_suites():
    # Sensor-layout experiments rely on this: the suites follow the robot's name and body.
    import dataclasses

    other_sensors = dataclasses.replace(SWARM_ROBOT, sensor_directions=(0.5, 0.0, -0.5))
    for name in ("train", "unseen"):
        assert ScenarioSuite.builtin(name, other_sensors).to_dict() == ScenarioSuite.builtin(name, SWARM_ROBOT).to_dict()
    # Another name is another draw (documented on RobotSpec.name).
    renamed = dataclasses.replace(SWARM_ROBOT, name="my_swarm_robot")
    assert (ScenarioSuite.builtin("unseen", renamed).to_dict()["layouts"]
            != ScenarioSuite.builtin("unseen", SWARM_ROBOT).to_dict()["layouts"])


def test_suite_save_load_round_trip(tmp_path):
    suite = ScenarioSuite.generate(SWARM_ROBOT, n_layouts=2, pairs_per_layout=3, seed=11, name="mine")
    path = tmp_path / "suite.json"
    suite.save(path)
    loaded = ScenarioSuite.load(path)
    assert loaded == suite and loaded.name == "mine" and loaded.seed == 11 and len(loaded.layouts) == 2
    for key, value in suite.arrays().items():
        np.testing.assert_array_equal(loaded.arrays()[key], value)
    env = gym.make("mentor/SwarmNavigation-v0", scenarios=loaded)
    assert env.unwrapped.scenarios is loaded and len(env.unwrapped.scenarios) == 6


def test_bad_arguments_raise_value_errors_naming_them():
    with pytest.raises(ValueError, match="scenarios"):
        gym.make("mentor/UGVNavigation-v0", scenarios="test")
    with pytest.raises(ValueError, match="sensor_noise"):
        gym.make("mentor/UGVNavigation-v0", sensor_noise=-0.1)
    with pytest.raises(ValueError, match="robot"):
        mentor_envs.NavigationEnv(robot="quadcopter")
    layout = Layout((10.0, 10.0), ((4.0, 4.0, 6.0, 6.0),))
    with pytest.raises(ValueError, match="start"):
        Scenario(layout, (5.0, 5.0, 0.0), (1.0, 1.0))
    with pytest.raises(ValueError, match="goal"):
        Scenario(layout, (1.0, 1.0, 0.0), (5.5, 4.5))
    # The start point is free but the UGV's body there overlaps the obstacle.
    grazing = ScenarioSuite("grazing", [Scenario(layout, (3.9, 5.0, 0.0), (9.0, 9.0))])
    with pytest.raises(ValueError, match="scenarios"):
        gym.make("mentor/UGVNavigation-v0", scenarios=grazing)
    with pytest.raises(ValueError, match="obstacles"):
        Layout((10.0, 10.0), ((4.0, 4.0, 11.0, 6.0),))
    with pytest.raises(ValueError, match="arena_size"):
        Layout((-1.0, 10.0))
    with pytest.raises(ValueError, match="obstacle_counts"):
        generate_layout(np.random.default_rng(0), 12.0, (40, 0, 0, 0), (1.5, 2.0), 0.5)
    with pytest.raises(ValueError, match="distance_range"):
        sample_start_goal(np.random.default_rng(0), layout, UGV, (0.5, 2.0), 3)
    with pytest.raises(ValueError, match="options"):
        gym.make("mentor/UGVNavigation-v0").reset(options={"scenario": 80})
