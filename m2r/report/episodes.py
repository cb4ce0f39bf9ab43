"""Each evaluation of run folders episode by episode: is a low mean score every episode, or one episode that
lost the task?

    python -m m2r.report.episodes RUN_DIR... [--file eval_50_episodes.csv]

Prints, per evaluation of a run's ``eval_episodes.csv``: the mean score, the median episode's score, the
successes, and every episode scoring below 0.5 (index, score, length). Evaluations reseed identically, so
episode i starts from the same initial state at every evaluation of a run. ``--file`` reads another file of
the same columns (``m2r eval --csv``, such as the 50 fresh episodes of ``eval_50_episodes.csv``) and ends
with the runs' mean ± std (ddof 0) of their last evaluation's mean score.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from m2r.run_folder import EPISODES_FILE, read_config, read_eval_csv
from m2r.scores import expert_score

LOW = 0.5  # an episode scoring below this is listed


def summarise(run: Path, name: str = EPISODES_FILE) -> tuple[list[str], float | None]:
    """One line per evaluation of ``run`` in its file ``name`` (after a line naming the run), and the last
    evaluation's mean score (``None`` when the file holds no episode)."""
    env = read_config(run)["env"]
    path = run / name
    episodes = read_eval_csv(path) if path.is_file() else []
    if not episodes:
        return [f"{run.name}: no {name}"], None
    lines, last = [run.name], None
    for t in sorted({e["timesteps"] for e in episodes}):
        mine = [e for e in episodes if e["timesteps"] == t]
        scores = np.asarray(expert_score(env, [e["return"] for e in mine]), dtype=float)
        low = [f"#{int(e['episode'])} {s:.2f} ({int(e['length'])} steps)" for e, s in zip(mine, scores) if s < LOW]
        lines.append(
            f"  {int(t):>7}: mean {np.mean(scores):5.2f}  median {np.median(scores):5.2f}  "
            f"success {int(sum(e['success'] for e in mine))}/{len(mine)}  below {LOW}: {', '.join(low) or '-'}"
        )
        last = float(np.mean(scores))
    return lines, last


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m m2r.report.episodes", description=__doc__.split("\n")[0])
    parser.add_argument("runs", nargs="+", type=Path, help="m2r finetune run folders")
    parser.add_argument("--file", help=f"a file of {EPISODES_FILE}'s columns in each run (default: {EPISODES_FILE})")
    args = parser.parse_args(argv)
    means = []
    for run in args.runs:
        lines, last = summarise(run, args.file or EPISODES_FILE)
        print("\n".join(lines))
        if last is not None:
            means.append(last)
    if args.file and means:
        print(f"{len(means)} runs, last evaluation: mean {np.mean(means):.2f} ± {np.std(means):.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
