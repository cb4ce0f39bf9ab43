"""Each evaluation of run folders episode by episode (their eval_episodes.csv): is a low mean score every
episode, or one episode that lost the task?

    python docs/results/study/episodes.py RUN_DIR... [--file eval_50_episodes.csv]

Prints, per evaluation: the mean score, the median episode's score, the successes, and every episode
scoring below 0.5 (index, score, length). Evaluations reseed identically, so episode i starts from the
same initial state at every evaluation of a run. ``--file`` reads another file of the same columns
(``m2r eval --csv``) and ends with the runs' mean ± std (ddof 0) of their last evaluation's mean.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from m2r.run_folder import EPISODES_FILE, read_config, read_eval_csv
from m2r.scores import expert_score


def summarise(run: Path, name: str = EPISODES_FILE) -> tuple[list[str], float | None]:
    """One line per evaluation of ``run`` in its file ``name``, and the last evaluation's mean score (None
    without episodes)."""
    env = read_config(run)["env"]
    episodes = read_eval_csv(run / name)
    if not episodes:
        return [f"{run.name}: no {name} (written by runs from 2026-12-18 on)"], None
    lines = [run.name]
    for t in sorted({e["timesteps"] for e in episodes}):
        mine = [e for e in episodes if e["timesteps"] == t]
        scores = expert_score(env, [e["return"] for e in mine])
        low = [f"#{int(e['episode'])} {s:.2f} ({int(e['length'])} steps)" for e, s in zip(mine, scores) if s < 0.5]
        lines.append(
            f"  {int(t):>7}: mean {np.mean(scores):5.2f}  median {np.median(scores):5.2f}  "
            f"success {int(sum(e['success'] for e in mine))}/{len(mine)}  below 0.5: {', '.join(low) or '-'}"
        )
    return lines, float(np.mean(scores))


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+", type=Path)
    parser.add_argument("--file", help=f"a file of {EPISODES_FILE}'s columns in each run (default: {EPISODES_FILE})")
    args = parser.parse_args()
    means = []
    for run in args.runs:
        lines, last = summarise(run, args.file or EPISODES_FILE)
        print("\n".join(lines))
        if last is not None:
            means.append(last)
    if args.file and means:
        print(f"{len(means)} runs, last evaluation: mean {np.mean(means):.2f} ± {np.std(means):.2f}")
