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


def same_run(a, b):
    """Whether two models ran the same run: history, population, best genome and steps."""
    return (history_without_times(a) == history_without_times(b)
            and [genome_arrays(g) for g in a.population] == [genome_arrays(g) for g in b.population]
            and genome_arrays(a.best_genome) == genome_arrays(b.best_genome) and a.num_timesteps == b.num_timesteps)
