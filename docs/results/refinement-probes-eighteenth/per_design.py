import sys, numpy as np, torch
import mentor_envs  # noqa
from mentor_trainer import MENTOR
from mentor_trainer.assessment import evaluate_seeded, fresh_seeds
from mentor_envs.layouts import ScenarioSuite
torch.set_num_threads(1)
ENV = "mentor/UGVNavigation-v0"
tot = {}
for s in sys.argv[1:]:
    m = MENTOR.load(f"/tmp/exp18/models/dual-seed{s}.zip", n_workers=1)
    kw = {k: v for k, v in m.env_kwargs.items() if k != "scenarios"}
    for suite in ("train", "validation", "unseen-large"):
        st = ScenarioSuite.builtin(suite, "ugv")
        layouts = st.layouts
        lay_index = [layouts.index(sc.layout) for sc in st]
        n = len(st)
        r = evaluate_seeded(m, ENV, fresh_seeds(n), env_kwargs={**kw, "scenarios": suite}, scenarios=list(range(n)),
                            info_keys=("is_success", "performance", "collision"))
        succ = np.asarray(r.info["is_success"], dtype=float) if hasattr(r, "info") else None
        tot.setdefault(suite, []).append((np.array(lay_index), succ, np.asarray(r.info["collision"], dtype=float)))
    m.close()
for suite, items in tot.items():
    li = items[0][0]
    s = np.mean([it[1] for it in items], axis=0); c = np.mean([it[2] for it in items], axis=0)
    if suite == "unseen-large":
        print(suite, "success", s.mean().round(3), "collision", c.mean().round(3), "per layout", [round(s[li == k].mean(), 2) for k in range(5)])
    else:
        d = li % 8
        print(suite, "success", s.mean().round(3), "collision", c.mean().round(3))
        print("  per design success", [round(s[d == k].mean(), 2) for k in range(8)])
        print("  per design collision", [round(c[d == k].mean(), 2) for k in range(8)])
