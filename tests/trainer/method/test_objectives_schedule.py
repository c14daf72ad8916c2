"""Objectives (performance, experience gain, custom) and the single / dual schedules."""

import json

import numpy as np
import pytest

import mentor_envs  # noqa: F401  (registers the navigation envs)
from mentor_trainer import MENTOR
from mentor_trainer.method.experience import mst_length
from mentor_trainer.method.objectives import ExperienceGain, GenerationRecord

SWARM = "mentor/SwarmNavigation-v0"
TINY = dict(population_size=10, episodes_per_genome=3, top_extra_episodes=2, top_fraction=0.2, n_workers=0)


def strip_times(history):
    drop = {"eval_seconds", "generation_seconds", "steps_per_second", "time_split", "evaluation_split"}
    return [{k: v for k, v in h.items() if k not in drop} for h in history]


def test_performance_objective_reads_thesis_f_i():
    model = MENTOR(SWARM, objectives=["performance"], seed=0, **TINY)
    model.learn(n_generations=1)
    perf = model.history[0]["objectives"]["performance"]
    # f_i is in (0, 1] for a failure and in [1, 2] for a success
    assert 0 < perf["mean"] <= 2 and 0 < perf["best"] <= 2
    # the best genome is reported from the most-evaluated (top) group, on all its episodes
    line = model.history[0]
    assert line["episodes"] == 10 * 3 + 2 * 2
    assert model.n_sensors == 3


def test_experience_gain_is_the_mst_of_the_union_of_scaled_points():
    class FakeModel:
        import gymnasium as gym

        observation_space = gym.spaces.Box(0.0, 2.0, (4,))
        action_space = gym.spaces.Box(-1.0, 1.0, (1,))
        n_sensors = 2

    objective = ExperienceGain(max_points=1000)
    objective.setup(FakeModel())
    rng = np.random.default_rng(0)
    # rows: obs(4) action(1) next_obs(4); genome 0 has two episodes, genome 1 one (plus a phase-1 extra)
    episodes = [rng.uniform(0, 2, size=(t, 9)) for t in (5, 7, 6, 4)]
    episodes[1][:3] = episodes[0][:3]  # duplicated experience across scenarios counts once
    record = GenerationRecord(
        n_genomes=2,
        genome_index=np.array([0, 0, 1, 1]),
        returns=np.zeros(4),
        lengths=np.array([5, 7, 6, 4]),
        transitions=episodes,
        phase=np.array([0, 0, 0, 1]),
        rng=rng,
    )
    gains = objective(record)
    columns = [0, 1, 4, 5, 6]  # two sensors, the action, two next sensors
    scale = np.array([2.0, 2.0, 2.0, 2.0, 2.0])
    union0 = np.concatenate(episodes[:2])[:, columns] / scale
    expected0 = mst_length(union0)
    expected1 = mst_length(episodes[2][:, columns] / scale)  # the phase-1 extra episode is left out
    assert gains[0] == pytest.approx(expected0, rel=1e-9)
    assert gains[1] == pytest.approx(expected1, rel=1e-9)


def test_experience_gain_sees_the_readings_as_proximities_when_the_network_does():
    import gymnasium as gym

    from mentor_trainer.evaluation.spaces import ObservationAdapter

    space = gym.spaces.Box(np.zeros(3, np.float32), np.array([4.0, 4.0, 10.0], np.float32))

    class FakeModel:
        observation_space = space
        action_space = gym.spaces.Box(-1.0, 1.0, (1,))
        n_sensors = 2

        def __init__(self, encoding):
            self.observation_adapter = ObservationAdapter(space, "bounds", encoding, n_sensors=2)

    rng = np.random.default_rng(0)
    rows = rng.uniform(0, 4, size=(12, 7))  # obs(3) action(1) next_obs(3)
    rows[:, 3] = rng.uniform(-1, 1, size=12)
    record = GenerationRecord(1, np.array([0]), np.zeros(1), np.array([12]), transitions=[rows],
                              phase=np.zeros(1, dtype=np.int64), rng=np.random.default_rng(0))
    proximity, distance = ExperienceGain(), ExperienceGain()
    proximity.setup(FakeModel("proximity"))
    distance.setup(FakeModel("distance"))
    prox = lambda d: 2.0 * np.exp(-d / 0.5) - 1.0  # noqa: E731  (the map for a 4 m range)
    expected = np.column_stack([prox(rows[:, :2]) / 2, rows[:, 3] / 2, prox(rows[:, 4:6]) / 2])
    assert np.allclose(proximity.points(record, 0), expected, atol=1e-6)
    assert np.allclose(distance.points(record, 0), rows[:, [0, 1, 3, 4, 5]] / np.array([4, 4, 2, 4, 4]))
    assert proximity(record)[0] == pytest.approx(mst_length(expected), rel=1e-5)


def test_remembered_readings_reach_the_network_but_not_the_experience_points():
    """With ``sensor_memory`` the network sees the earlier readings too (as proximities,
    like the current ones), while experience gain keeps the thesis's points: the current
    readings, the action and the next readings."""
    import gymnasium as gym

    model = MENTOR(SWARM, preset="tuned", objectives=["performance", "experience"], seed=0,
                   env_kwargs={"sensor_memory": 2}, **{**TINY, "validation_champions": 0})
    plain = MENTOR(SWARM, preset="tuned", objectives=["performance", "experience"], seed=0, n_workers=0)
    assert model.layout.n_inputs == plain.layout.n_inputs + 2 * 3
    assert model.observation_adapter.proximity_sensors == 9 and model.n_sensors == 3
    env = gym.make(SWARM, **{k: v for k, v in model.env_kwargs.items()})
    obs, _ = env.reset(seed=0)
    obs[:9] = [0.0, 0.1, 0.5, 0.2, 0.3, 0.4, 0.05, 0.5, 0.25]
    inputs = model.observation_adapter(obs[None])[0]
    np.testing.assert_allclose(inputs[:9], 2 * np.exp(-obs[:9] / 0.0625) - 1, rtol=1e-5)
    rng = np.random.default_rng(1)
    width = model.observation_space.shape[0]
    rows = np.abs(rng.normal(0.2, 0.1, size=(6, 2 * width + 2)))
    record = GenerationRecord(1, np.array([0]), np.zeros(1), np.array([6]), transitions=[rows],
                              phase=np.zeros(1, dtype=np.int64), rng=np.random.default_rng(0))
    points = model.objectives[1].points(record, 0)
    # The same columns a model without memory takes from its shorter rows.
    short = np.concatenate([rows[:, :3], rows[:, 9:width], rows[:, width:width + 2],
                            rows[:, width + 2:width + 5], rows[:, width + 11:]], axis=1)
    short_record = GenerationRecord(1, np.array([0]), np.zeros(1), np.array([6]), transitions=[short],
                                    phase=np.zeros(1, dtype=np.int64))
    np.testing.assert_allclose(points, plain.objectives[1].points(short_record, 0))
    model.learn(n_generations=1)
    action, _ = model.predict(obs)
    assert env.action_space.contains(action)


def test_experience_gain_cap_bounds_points():
    import gymnasium as gym

    class FakeModel:
        observation_space = gym.spaces.Box(0.0, 1.0, (2,))
        action_space = gym.spaces.Box(0.0, 1.0, (1,))
        n_sensors = 2

    rng = np.random.default_rng(3)
    transitions = [rng.uniform(0, 1, size=(200, 5))]
    record = GenerationRecord(1, np.array([0]), np.zeros(1), np.array([200]), transitions=transitions,
                              phase=np.zeros(1, dtype=np.int64), rng=np.random.default_rng(0))
    capped, uncapped = ExperienceGain(max_points=5), ExperienceGain(max_points=10_000)
    capped.setup(FakeModel())
    uncapped.setup(FakeModel())
    full = uncapped(record)[0]
    assert full == pytest.approx(mst_length(transitions[0]), rel=1e-9)
    small = capped(record)[0]
    assert 0 < small < full  # 5 of the 200 points: a much shorter tree
    with pytest.raises(ValueError, match="max_points"):
        ExperienceGain(max_points=1)


def test_custom_objective_protocol():
    class Survival:
        name = "survival"
        info_keys = ()
        needs_transitions = False

        def __call__(self, record):
            return record.per_genome_mean(record.lengths.astype(float))

    model = MENTOR("CartPole-v1", objectives=[Survival()], seed=0, **TINY)
    model.learn(n_generations=2)
    assert model.history[-1]["objectives"]["survival"]["best"] > 0
    with pytest.raises(ValueError, match="objectives"):
        MENTOR("CartPole-v1", objectives=[object()], **TINY)


def test_dual_schedule_switches_stage_and_keeps_evaluations_equal(tmp_path):
    dual = MENTOR(SWARM, schedule="dual", objectives=["performance", "experience"], seed=1,
                  stage2_seed_fraction=0.5, run_dir=tmp_path / "dual", **TINY)
    single = MENTOR(SWARM, schedule="single", objectives=["performance", "experience"], seed=1, **TINY)
    dual.learn(n_generations=4)
    single.learn(n_generations=4)
    assert [h["stage"] for h in dual.history] == [1, 1, 2, 2]
    assert [h["stage"] for h in single.history] == [1, 1, 1, 1]
    assert [h["episodes"] for h in dual.history] == [h["episodes"] for h in single.history]

    lines = [json.loads(line) for line in (tmp_path / "dual" / "generations.jsonl").read_text().splitlines()]
    assert len(lines) == 4
    for line in lines:
        assert len(line["genome_objectives"]) == 10 and len(line["genome_objectives"][0]) == 2
        assert line["objective_names"] == ["performance", "experience"]
        assert all(line["genome_ranks"][i] == 0 for i in line["pareto_front"])
        assert len(line["genome_niches"]) == 10 and len(line["genome_complexity"]) == 10
    # stage 2's first population holds stage 1's best half (Pareto rank, then crowding) unchanged
    from mentor_trainer.method.selection import elite_indices, multi_objective_scores

    last_stage1 = lines[1]
    seeds = elite_indices(multi_objective_scores(np.array(last_stage1["genome_objectives"])), 5)
    seed_keys = {last_stage1["genome_keys"][i] for i in seeds}
    assert seed_keys <= set(lines[2]["genome_keys"])
    others = set(last_stage1["genome_keys"]) - seed_keys
    assert not others & set(lines[2]["genome_keys"])  # the rest are new children


def test_dual_schedule_resume_matches_unbroken(tmp_path):
    from stable_baselines3.common.callbacks import BaseCallback

    kwargs = dict(schedule="dual", objectives=["performance", "experience"], seed=2, **TINY)
    unbroken = MENTOR(SWARM, **kwargs)
    unbroken.learn(n_generations=4)

    class StopAfterOne(BaseCallback):
        def _on_step(self):
            return False

    first = MENTOR(SWARM, **kwargs)
    first.learn(n_generations=4, callback=StopAfterOne())  # the full budget fixes the stage switch
    first.save(tmp_path / "ckpt.zip")
    resumed = MENTOR.load(tmp_path / "ckpt.zip")
    resumed.learn(n_generations=3, reset_num_timesteps=False)
    assert strip_times(resumed.history) == strip_times(unbroken.history)


def test_time_budget_stops_training_and_puts_the_dual_switch_at_its_fraction(monkeypatch):
    import time
    import types

    import mentor_trainer.run.generation as generation

    # A clock that moves only while a generation is evaluated: one second a generation.
    clock = {"now": 0.0}
    monkeypatch.setattr(generation, "time", types.SimpleNamespace(perf_counter=lambda: clock["now"], time=time.time))
    model = MENTOR(SWARM, schedule="dual", objectives=["performance", "experience"], seed=3, **TINY)
    evaluate = generation.evaluate_population

    def one_second_evaluation(*args, **kwargs):
        clock["now"] += 1.0
        return evaluate(*args, **kwargs)

    monkeypatch.setattr(generation, "evaluate_population", one_second_evaluation)
    model.learn(total_timesteps=10**9, n_generations=100, max_seconds=4.0)
    # 4 generations of 1 s each; stage 1 for half the seconds, not half the (unreached) step cap
    assert [h["stage"] for h in model.history] == [1, 1, 2, 2]
    assert sum(h["generation_seconds"] for h in model.history) == pytest.approx(4.0)
    # a resumed call counts its own seconds
    model.learn(n_generations=100, max_seconds=2.0, reset_num_timesteps=False)
    assert len(model.history) == 6


def test_a_checkpoint_carries_the_training_seconds_of_a_time_planned_switch(tmp_path):
    model = MENTOR(SWARM, schedule="dual", objectives=["performance", "experience"], seed=3, **TINY)
    model.learn(n_generations=1, max_seconds=1e6)  # plans the switch at 5e5 training seconds
    model.save(tmp_path / "ckpt.zip")
    loaded = MENTOR.load(tmp_path / "ckpt.zip")
    saved, restored = model.get_state()["schedule_state"], loaded.get_state()["schedule_state"]
    assert restored["switch"] == saved["switch"] and restored["switch"]["seconds"] == pytest.approx(5e5)
    assert restored["train_seconds"] == pytest.approx(saved["train_seconds"]) and restored["train_seconds"] > 0


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "60", True])
def test_max_seconds_must_be_a_positive_number(bad):
    model = MENTOR(SWARM, objectives=["performance"], seed=0, **TINY)
    with pytest.raises(ValueError, match="max_seconds"):
        model.learn(max_seconds=bad)


def test_dual_needs_two_objectives():
    with pytest.raises(ValueError, match="dual"):
        MENTOR(SWARM, schedule="dual", objectives=["performance"], **TINY)


@pytest.mark.parametrize("stage2_selection", ["rank_proportionate", "tournament"])
def test_stage2_selects_parents_as_configured(monkeypatch, stage2_selection):
    import mentor_trainer.method.reproduction as reproduction

    calls = []
    for name in ("tournament_select", "rank_proportionate_select"):
        original = getattr(reproduction, name)

        def spy(*args, _original=original, _name=name, **kwargs):
            # model.generation counts finished generations: this one is the next.
            calls.append((model.generation + 1, _name))
            return _original(*args, **kwargs)

        monkeypatch.setattr(reproduction, name, spy)
    model = MENTOR(SWARM, schedule="dual", objectives=["performance", "experience"], seed=3,
                   stage2_selection=stage2_selection, **TINY)
    model.learn(n_generations=4)
    # Reproduction after generation 4 (stage 2, not the switch) is the one to check;
    # stage 1's is always a tournament.
    used_in_stage2 = {name for generation, name in calls if generation == 4}
    used_in_stage1 = {name for generation, name in calls if generation == 1}
    assert used_in_stage1 == {"tournament_select"}
    assert used_in_stage2 == {"tournament_select" if stage2_selection == "tournament" else "rank_proportionate_select"}
