"""The edge heading of each evaluation episode of EdgeFollow run folders (episode i of eval_episodes.csv).

    python docs/results/study/eval_headings.py RUN_DIR...

Replays the run's evaluation env with its evaluation seed (the run's seed + 10,000, reseeded
identically at every evaluation) under the zero action, and prints the heading, in degrees, that each
of its episodes starts with. No model is needed: an episode's start does not depend on the policy.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from m2r.rl.train import make_run_env
from m2r.run_folder import read_config
from m2r.viz.policy import task_of


def headings(run: Path) -> list[float]:
    """Degrees, one per evaluation episode of ``run`` (its config.yaml's ``eval_episodes``)."""
    cfg = read_config(run)
    seed = cfg["seed"] + 10_000
    env = make_run_env(cfg, run, 1, seed, subproc=False, training=False)
    env.seed(seed)
    env.reset()
    task = task_of(env)
    out = []
    for _ in range(cfg["eval_episodes"]):
        out.append(math.degrees(task.heading))
        done = False
        while not done:
            done = bool(env.step(np.zeros((1, *env.action_space.shape), dtype=np.float32))[2][0])
    env.close()
    return out


if __name__ == "__main__":
    for path in sys.argv[1:]:
        print(Path(path).name, " ".join(f"#{i} {h:.1f}" for i, h in enumerate(headings(Path(path)))))
