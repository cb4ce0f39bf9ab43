"""How often each PPO method of a 100k variant falls below the expert's level after it got there:
per method and variant, the scores at 10k, 50k and 100k (mean ± std over seeds), the evaluations at or above 0.9
from 20k to 60k and from 70k to 100k, the mean of all from 20k, and the 50-fresh-episode score of the 100k
policies where it was measured.

    python docs/results/study/ppo_drops.py [--task TASK] [--obs-mode MODE] [VARIANT ...]
    # default: edge_follow, visuotactile, 100k 100k-linear-lr

The variant "none" stands for the runs without one (such as the presets' PPO-state runs).
"""

import argparse
import glob
from pathlib import Path

import numpy as np

from m2r.report import load_run
from m2r.run_folder import read_eval_csv
from m2r.scores import normalized_score, reference_returns

RESULTS = Path(__file__).resolve().parents[3] / "studies"  # <task>/runs/<grid>/<run>__s<seed>__<steps>-<digest>
METHODS = [("m2curl_ppo__joint__visuotactile", "M2CURL-PPO"), ("rad_ppo__scratch__visuotactile", "RAD-PPO"),
           ("ppo__scratch__visuotactile", "PPO"), ("ppo__scratch__state", "PPO-state")]  # fmt: skip


def at(run, score: np.ndarray, step: int) -> float:
    """The score of the last evaluation at or before ``step``."""
    return float(score[np.searchsorted(run.timesteps, step, side="right") - 1])


def fresh_score(path: str, references: tuple[float, float]) -> float | None:
    """The policy's mean score on the 50 fresh episodes (eval_50_episodes.csv), if it was played on them."""
    csv = Path(path) / "eval_50_episodes.csv"
    if not csv.is_file():
        return None
    return float(np.mean(normalized_score(np.array([r["return"] for r in read_eval_csv(csv)]), references)))


def pm(values: list[float]) -> str:
    return f"{np.mean(values):.2f} ± {np.std(values):.2f}" if values else "—"


parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--task", default="edge_follow", help="a study of studies/ (default: edge_follow)")
parser.add_argument(
    "--obs-mode", default="visuotactile", help="the pixel methods' observation mode (default: visuotactile)"
)
parser.add_argument("variants", nargs="*", default=["100k", "100k-linear-lr"])
args = parser.parse_args()
methods = [(key.replace("__visuotactile", f"__{args.obs_mode}"), name) for key, name in METHODS]
print("| method | variant | seeds | 10k | 50k | 100k (last) | evaluations ≥ 0.9, 20k–60k | 70k–100k | mean from 20k | "
      "100k policy, 50 fresh episodes |")  # fmt: skip
print("|---|---|---|---|---|---|---|---|---|---|")
for variant in args.variants:
    for key, name in methods:
        suffix = "" if variant == "none" else f"__{variant}"
        paths = sorted(glob.glob(str(RESULTS / args.task / "runs" / "*" / f"m2r-*__{key}{suffix}__s[0-9]__*")))
        runs = [r for r in (load_run(Path(p)) for p in paths) if r is not None and r.state == "done"]
        if not runs:
            continue
        refs = reference_returns(runs[0].env)
        scores = [normalized_score(r.returns, refs) for r in runs]
        late = np.concatenate([s[(r.timesteps >= 20_000)] for r, s in zip(runs, scores)])
        middle = np.concatenate([s[(r.timesteps >= 20_000) & (r.timesteps <= 60_000)] for r, s in zip(runs, scores)])
        end = np.concatenate([s[(r.timesteps >= 70_000)] for r, s in zip(runs, scores)])
        fresh = [(r.seed, f) for r, f in ((r, fresh_score(str(r.path), refs)) for r in runs) if f is not None]
        cells = [pm([at(r, s, t) for r, s in zip(runs, scores)]) for t in (10_000, 50_000)]
        last = ", ".join(f"{s[-1]:.2f}" for s in scores)
        each = ", ".join(f"s{seed} {f:.2f}" for seed, f in fresh)
        fresh_cell = f"{pm([f for _, f in fresh])} ({each})" if fresh else "—"
        print(f"| {name} | {variant} | {len(runs)} | {cells[0]} | {cells[1]} | {pm([s[-1] for s in scores])} ({last}) "
              f"| {int((middle >= 0.9).sum())} of {len(middle)} | {int((end >= 0.9).sum())} of {len(end)} "
              f"| {late.mean():.2f} | {fresh_cell} |")  # fmt: skip
