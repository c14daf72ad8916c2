"""The hand-written reference controller of the energy task: it survives whole spring days
of the train suite, explores, and beats standing still, on v1 and on v0's layout; it is a
policy like any other."""

import datetime

import numpy as np
import pytest

import mentor_envs  # noqa: F401
from baselines.solar_reference import SolarReferenceController
from mentor_envs.solar.campus import CampusSuite
from mentor_trainer.evaluation.assessment import evaluate_seeded, fresh_seeds

ENV = "mentor/SolarExploration-v1"
V0 = "mentor/SolarExploration-v0"
KEYS = ("task_completion", "min_charge_wh", "battery_empty", "constraint_violation")


class DoNothing:
    """Panels folded, no move: the robot only pays its always-on draw."""

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.atleast_2d(observation)
        actions = np.tile(np.array([0.0, -1.0, -1.0], dtype=np.float32), (len(obs), 1))
        return actions, state


def spring_days(suite_name: str = "train") -> list[int]:
    suite = CampusSuite.builtin(suite_name)
    return [i for i, s in enumerate(suite) if datetime.date.fromisoformat(s.date).month in (3, 4, 5)
            and s.weather["cover"] < 0.8]


@pytest.fixture(scope="module", params=[ENV, V0])
def spring_runs(request):
    env_id = request.param
    days = spring_days("train" if env_id == ENV else "train-v0")
    plan = dict(env_kwargs={"scenarios": "train"}, scenarios=days, info_keys=KEYS)
    import gymnasium as gym

    controller = SolarReferenceController.for_env(gym.make(env_id))
    reference = evaluate_seeded(controller, env_id, fresh_seeds(len(days)), **plan)
    idle = evaluate_seeded(DoNothing(), env_id, fresh_seeds(len(days)), **plan)
    return days, reference, idle


def test_the_train_suite_has_spring_days():
    assert len(spring_days()) >= 1


def test_reference_survives_every_spring_day_of_the_train_suite(spring_runs):
    days, reference, _ = spring_runs
    steps = mentor_envs.solar.env.SolarExplorationEnv().episode_steps
    min_charge = dict(zip(days, np.round(reference.info["min_charge_wh"], 2).tolist()))
    assert (reference.lengths == steps).all(), f"episode lengths {reference.lengths.tolist()}, min charge {min_charge}"
    assert not reference.info["battery_empty"].any(), f"min charge per scenario {min_charge}"
    assert (reference.info["min_charge_wh"] > 0.0).all(), f"min charge per scenario {min_charge}"


def test_reference_explores_and_beats_standing_still(spring_runs):
    _, reference, idle = spring_runs
    done, still = reference.info["task_completion"], idle.info["task_completion"]
    assert (done > 0.0).all(), f"task completion {done.tolist()}"
    assert done.mean() > still.mean(), f"reference {done.tolist()} vs standing still {still.tolist()}"


def test_predict_takes_one_observation_or_a_batch():
    import gymnasium as gym

    env = gym.make(ENV)
    obs, _ = env.reset(seed=0)
    controller = SolarReferenceController()
    one, state = controller.predict(obs, deterministic=True)
    batch, _ = controller.predict(np.stack([obs, obs]))
    env.close()
    assert one.shape == (3,) and state is None
    assert batch.shape == (2, 3)
    assert env.action_space.contains(one)
    np.testing.assert_array_equal(batch[0], one)
    with pytest.raises(ValueError, match="observation"):
        controller.predict(np.zeros(5))
    with pytest.raises(ValueError, match="for_env"):  # a v0 observation given to the v1 layout
        controller.predict(np.zeros(42))


def test_on_v1_the_reference_covers_most_of_the_unseen_regions_and_keeps_the_battery_up():
    import gymnasium as gym

    n = 6
    controller = SolarReferenceController.for_env(gym.make(ENV, scenarios="unseen"))
    result = evaluate_seeded(controller, ENV, fresh_seeds(n), env_kwargs={"scenarios": "unseen"},
                             scenarios=list(range(n)), info_keys=KEYS)
    assert result.info["task_completion"].mean() > 0.63, result.info["task_completion"].tolist()
    assert (result.info["constraint_violation"] == 0.0).all(), result.info["min_charge_wh"].tolist()


def test_reference_rejects_bad_parameters():
    with pytest.raises(ValueError, match="extent"):
        SolarReferenceController(extent=(0.0, 300.0))
    with pytest.raises(ValueError, match="decision_s"):
        SolarReferenceController(decision_s=-1.0)
