"""Each evaluation of run folders episode by episode (their eval_episodes.csv): is a low mean score every
episode, or one episode that lost the task?

    python docs/results/study/episodes.py RUN_DIR...

Prints, per evaluation: the mean score, the median episode's score, the successes, and every episode
scoring below 0.5 (index, score, length). Evaluations reseed identically, so episode i starts from the
same initial state at every evaluation of a run.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from m2r.run_folder import EPISODES_FILE, read_config, read_eval_csv
from m2r.scores import expert_score


def summarise(run: Path) -> list[str]:
    """One line per evaluation of ``run``."""
    env = read_config(run)["env"]
    episodes = read_eval_csv(run / EPISODES_FILE)
    if not episodes:
        return [f"{run.name}: no {EPISODES_FILE} (written by runs from 2026-12-18 on)"]
    lines = [run.name]
    for t in sorted({e["timesteps"] for e in episodes}):
        mine = [e for e in episodes if e["timesteps"] == t]
        scores = expert_score(env, [e["return"] for e in mine])
        low = [f"#{int(e['episode'])} {s:.2f} ({int(e['length'])} steps)" for e, s in zip(mine, scores) if s < 0.5]
        lines.append(
            f"  {int(t):>7}: mean {np.mean(scores):5.2f}  median {np.median(scores):5.2f}  "
            f"success {int(sum(e['success'] for e in mine))}/{len(mine)}  below 0.5: {', '.join(low) or '-'}"
        )
    return lines


if __name__ == "__main__":
    for path in sys.argv[1:]:
        print("\n".join(summarise(Path(path))))
