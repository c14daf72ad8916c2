"""Preset aliases: 'thesis' and 'tuned' follow the env; what the tuned navigation presets change."""


import gymnasium as gym
import pytest

from mentor_trainer import MENTOR
from mentor_trainer.presets import resolve_preset
from tests.models import small_model


def test_thesis_preset_alias_follows_the_env():
    model = MENTOR("LunarLander-v3", preset="thesis", population_size=4, n_workers=0)
    assert model.preset == "thesis-lunarlander" and model.config.weight_mutation_prob == 0.085
    with pytest.raises(ValueError, match="thesis"):
        MENTOR("CartPole-v1", preset="thesis", n_workers=0)


def test_tuned_preset_alias_follows_the_env():
    model = MENTOR("LunarLander-v3", preset="tuned", population_size=4, n_workers=0)
    assert model.preset == "tuned-lunarlander"
    assert model.config.initial_topology == "minimal" and model.config.validation_champions == 12
    assert all(g.num_hidden == 0 for g in model.population)
    model = MENTOR("Pendulum-v1", preset="tuned", population_size=4, n_workers=0)
    assert model.config.hidden_alpha == 3.0 and model.config.episodes_per_genome == 6
    model = MENTOR("LunarLanderContinuous-v3", preset="tuned", n_workers=0)
    assert model.preset == "tuned-lunarlander-continuous" and len(model.population) == 30
    with pytest.raises(ValueError, match="tuned"):
        MENTOR("CartPole-v1", preset="tuned", n_workers=0)


def test_tuned_navigation_presets_narrow_the_moves_and_feed_proximities():
    import math

    import mentor_envs  # noqa: F401  (registers the navigation ids)

    for env_id, thesis, longest in (("mentor/UGVNavigation-v0", "thesis-ugv", 1.0),
                                    ("mentor/SwarmNavigation-v0", "thesis-swarm", 0.04)):
        tuned = MENTOR(env_id, preset="tuned", n_workers=0)
        reference = MENTOR(env_id, preset=thesis, n_workers=0)
        assert tuned.preset == resolve_preset("tuned", env_id) != thesis
        assert tuned.observation_adapter.proximity_sensors == tuned.n_sensors == (8 if "UGV" in env_id else 3)
        assert reference.observation_adapter.proximity_sensors == 0
        assert tuned.action_space.high.tolist() == pytest.approx([math.pi / 2, longest])
        assert reference.action_space.high[0] == pytest.approx(math.pi)
        assert tuned.observation_space.shape == reference.observation_space.shape  # no pose either
        # The user's env kwargs still win over the preset's.
        wide = MENTOR(env_id, preset="tuned", env_kwargs={"rotate_range": [-3.0, 3.0]}, n_workers=0)
        assert wide.action_space.high.tolist() == pytest.approx([3.0, longest])
        for model in (tuned, reference, wide):
            model.close()
    # A user with a training suite of their own can refine on it instead of train-large.
    own = MENTOR("mentor/UGVNavigation-v0", preset="tuned", refinement_scenarios=None, refinement_episodes=None,
                 n_workers=0)
    assert (own.config.refinement_scenarios, own.config.refinement_episodes) == (None, None)
    assert own.config.refinement_fraction == pytest.approx(1 / 3)
    own.close()
    # With an env instance the preset cannot change the env: said, not silently ignored.
    with pytest.warns(UserWarning, match="apply only when env is an id"):
        MENTOR(gym.make("mentor/UGVNavigation-v0"), preset="tuned-ugv", n_workers=0).close()


def test_presets_and_empty_start():
    model = MENTOR("CartPole-v1", preset="thesis-lunarlander", population_size=10, n_workers=0)
    assert model.config.weight_mutation_prob == 0.085 and model.config.population_size == 10
    minimal = small_model(initial_topology="minimal")
    assert all(g.num_hidden == 0 for g in minimal.population)
    prescribed = small_model()
    assert all(g.num_hidden == 3 for g in prescribed.population)  # round(sqrt(4 inputs * 2 outputs))
