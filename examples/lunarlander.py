"""Evolve a LunarLander-v3 controller with MENTOR and replay it on 100 fresh seeds.

    python examples/lunarlander.py
"""

from mentor_trainer import MENTOR
from mentor_trainer.evaluation.assessment import evaluate_seeded, fresh_seeds

if __name__ == "__main__":
    model = MENTOR("LunarLander-v3", seed=0, tensorboard_log="runs/lunarlander", verbose=0)
    model.learn(n_generations=60, progress_bar=True)
    model.save("runs/lunarlander/model.zip")
    result = evaluate_seeded(model, "LunarLander-v3", fresh_seeds(100))
    print(f"mean return on 100 fresh seeds: {result.mean_return:.1f} +- {result.std_return:.1f}")
    model.close()
