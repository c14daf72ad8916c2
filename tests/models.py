"""Small models the API tests share."""

from mentor_trainer import MENTOR

SMALL = dict(population_size=16, episodes_per_genome=2, top_extra_episodes=2, top_fraction=0.25, n_workers=0)


def small_model(env="CartPole-v1", seed=0, **kwargs):
    return MENTOR(env, seed=seed, **{**SMALL, **kwargs})


def history_without_times(model):
    drop = {"eval_seconds", "generation_seconds", "steps_per_second", "time_split", "evaluation_split"}
    return [{k: v for k, v in h.items() if k not in drop} for h in model.history]


def genome_arrays(genome):
    return {k: v.tolist() for k, v in genome.to_arrays().items()}
