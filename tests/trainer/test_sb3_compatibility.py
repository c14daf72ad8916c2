"""Stable-Baselines3's tools work unmodified: evaluate_policy, callbacks, the logger and TensorBoard."""

import math

import gymnasium as gym
from stable_baselines3.common.callbacks import (
    BaseCallback,
    CallbackList,
    CheckpointCallback,
    EvalCallback,
    StopTrainingOnRewardThreshold,
)
from stable_baselines3.common.evaluation import evaluate_policy

from mentor_trainer import MENTOR
from tests.models import small_model


def test_sb3_evaluate_policy_and_callbacks_work_unmodified(tmp_path):
    model = small_model()
    eval_env = gym.make("CartPole-v1")
    stop = StopTrainingOnRewardThreshold(reward_threshold=-1.0, verbose=0)  # stops at the first eval
    eval_cb = EvalCallback(eval_env, callback_on_new_best=stop, eval_freq=1, n_eval_episodes=2,
                           best_model_save_path=str(tmp_path / "best"), verbose=0)
    ckpt_cb = CheckpointCallback(save_freq=1, save_path=str(tmp_path / "ckpt"), name_prefix="mentor")
    model.learn(n_generations=5, callback=CallbackList([ckpt_cb, eval_cb]))
    assert model.generation == 1  # stopped by StopTrainingOnRewardThreshold after one generation
    # One evaluation ran (its mean is finite, -inf before any) and was the best so far.
    assert math.isfinite(eval_cb.last_mean_reward) and eval_cb.best_mean_reward == eval_cb.last_mean_reward
    assert (tmp_path / "best" / "best_model.zip").exists()
    checkpoints = list((tmp_path / "ckpt").glob("mentor_*_steps.zip"))
    assert len(checkpoints) == 1
    MENTOR.load(checkpoints[0])  # a checkpoint loads
    rewards, lengths = evaluate_policy(model, model.get_env(), n_eval_episodes=3, return_episode_rewards=True)
    # Three whole CartPole episodes through SB3's loop: +1 a step, so each return is its length.
    assert len(rewards) == len(lengths) == 3 and rewards == [float(n) for n in lengths]


def test_callback_on_step_fires_once_per_generation_and_can_stop():
    calls = []

    class Stopper(BaseCallback):
        def _on_step(self):
            calls.append((self.n_calls, self.num_timesteps, self.locals["stats"].generation))
            return self.n_calls < 3

    model = small_model()
    model.learn(n_generations=10, callback=Stopper())
    assert [c[0] for c in calls] == [1, 2, 3]
    assert [c[2] for c in calls] == [1, 2, 3]
    assert calls[-1][1] == model.num_timesteps
    assert model.generation == 3


def test_tensorboard_scalars_are_written(tmp_path):
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    model = small_model(tensorboard_log=str(tmp_path))
    model.learn(n_generations=2, tb_log_name="run")
    run_dirs = list(tmp_path.glob("run_*"))
    assert len(run_dirs) == 1
    events = EventAccumulator(str(run_dirs[0]))
    events.Reload()
    tags = set(events.Tags()["scalars"])
    for tag in ("objectives/best_return", "objectives/mean_return", "objectives/median_return", "niches/count",
                "niches/largest_share", "population/mean_complexity", "time/evaluations", "time/fps",
                "rollout/ep_rew_mean"):
        assert tag in tags, tag
    assert len(events.Scalars("objectives/best_return")) == 2
    assert "niches/sizes" in events.Tags()["images"]  # the niche-size figure of generation 1


def test_a_logger_given_with_set_logger_survives_learn_with_tensorboard_log(tmp_path):
    import csv

    from stable_baselines3.common.logger import configure

    model = small_model(tensorboard_log=str(tmp_path / "tb"))
    mine = configure(str(tmp_path / "mine"), ["csv"])
    model.set_logger(mine)
    model.learn(n_generations=2)
    model.learn(n_generations=1, reset_num_timesteps=False)
    assert model.logger is mine
    mine.close()
    with open(tmp_path / "mine" / "progress.csv") as f:
        rows = list(csv.DictReader(f))
    # One row a generation, both learn calls, and no TensorBoard folder of its own.
    assert len(rows) == 3 and "rollout/ep_rew_mean" in rows[0]
    assert not (tmp_path / "tb").exists()
    # SB3's time/fps: the learn call's steps over its whole wall time, so never above the
    # first generation's evaluation alone (time/eval_fps), which is part of that time.
    first = rows[0]
    assert 0 < int(first["time/fps"]) <= int(first["time/eval_fps"])
