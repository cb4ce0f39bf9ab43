"""How far each PPO update moved the policy: per 10k env steps, the mean over updates of SB3's logged approximate
KL, clip fraction, entropy loss and learning rate, of the KL that `target_kl` reads in an augmented run (on the
rollout's unshifted observations; logged by the runs made since the cap reads those), of the epochs each update ran
(fewer than n_epochs where `target_kl` stopped it) and the share of updates that took at least one minibatch step (a
stop at the first minibatch takes none), read from the run folder's tb/progress.csv (kept in data/, not committed).

    python docs/results/study/ppo_kl.py RUN [RUN ...] [--every 10000]
"""

import argparse
import csv
from pathlib import Path

import numpy as np

from m2r.run_folder import TB_DIR

COLUMNS = {"approx KL": "train/approx_kl", "rollout KL": "train/rollout_kl", "clip fraction": "train/clip_fraction",
           "entropy loss": "train/entropy_loss", "lr": "train/learning_rate"}  # fmt: skip


def epochs_per_update(rows: list[dict[str, str]]) -> np.ndarray:
    """Per progress row, the epochs of the update it logs (SB3's n_updates counts epochs); NaN before the first."""
    epochs, done = np.full(len(rows), np.nan), 0.0
    for i, row in enumerate(rows):
        if row.get("train/n_updates"):
            epochs[i], done = float(row["train/n_updates"]) - done, float(row["train/n_updates"])
    return epochs


def stepped(rows: list[dict[str, str]]) -> np.ndarray:
    """Per progress row, 1 if its update took a minibatch step (it logs a loss), 0 if none, NaN for no update."""
    return np.array([np.nan if not r.get("train/approx_kl") else float(bool(r.get("train/loss"))) for r in rows])


parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("runs", nargs="+", type=Path)
parser.add_argument("--every", type=int, default=10_000)
args = parser.parse_args()
for run in args.runs:
    if not (run / TB_DIR / "progress.csv").is_file():
        parser.error(f"{run}: no {TB_DIR}/progress.csv (it stays in data/ on the machine that made the run)")
    with open(run / TB_DIR / "progress.csv") as fh:
        rows = list(csv.DictReader(fh))
    steps = np.array([float(r["time/total_timesteps"]) for r in rows])
    values = {name: np.array([float(r.get(key) or "nan") for r in rows]) for name, key in COLUMNS.items()}
    values["epochs"] = epochs_per_update(rows)
    values["updates with a step"] = stepped(rows)
    print(f"\n{run.name}\n\n| env steps | " + " | ".join(values) + " |\n" + "|---" * (len(values) + 1) + "|")
    for start in range(0, int(steps.max()), args.every):
        window = (steps > start) & (steps <= start + args.every)
        cells = [f"{np.nanmean(v[window]):.3g}" if np.isfinite(v[window]).any() else "—" for v in values.values()]
        print(f"| {start // 1000}–{(start + args.every) // 1000}k | " + " | ".join(cells) + " |")
