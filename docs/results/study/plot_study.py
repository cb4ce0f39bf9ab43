"""The study's three panels (docs/study.md): PPO family, SAC on frozen encoders and the SAC family at batch 64,
EdgeFollow, score vs env steps.

    python docs/results/study/plot_study.py    # reads docs/results/rl/edge_follow, writes study_curves.png here
"""

import csv
import glob
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

HERE = Path(__file__).parent
RUNS = HERE.parent / "rl" / "edge_follow"
PANELS = {
    "PPO family (visuotactile 64 px; PPO-state on state)": [
        ("m2curl_ppo__joint__visuotactile", "M2CURL-PPO (joint)"),
        ("rad_ppo__scratch__visuotactile", "RAD-PPO"),
        ("ppo__scratch__visuotactile", "PPO"),
        ("ppo__frozen__visuotactile", "PPO, frozen pretrained encoder"),
        ("ppo__scratch__state", "PPO-state"),
    ],
    "SAC on a frozen encoder: what the encoder needs": [
        ("sac__frozen__visuotactile", "default (200 steps, 12 expert eps)"),
        ("sac__frozen__visuotactile__untrained-encoder", "untrained"),
        ("sac__frozen__tactile", "tactile only"),
        ("sac__frozen__visual", "visual only"),
        ("sac__scratch__state", "SAC-state"),
    ],
    "SAC family from pixels, batch 64 (SAC-state: 256)": [
        ("m2curl_sac__joint__visuotactile__batch-64", "M2CURL-SAC (joint)"),
        ("rad_sac__scratch__visuotactile__batch-64", "RAD-SAC"),
        ("sac__scratch__visuotactile__batch-64", "SAC (no augmentation)"),
        ("sac__finetune__visuotactile__batch-64", "SAC, fine-tuning the pretrained encoder"),
        ("sac__frozen__visuotactile__batch-64", "SAC, frozen pretrained encoder"),
        ("sac__scratch__state", "SAC-state"),
    ],
}


def value_at(curve: list[tuple[float, float]], g: float) -> float:
    """A run's score at step g: its last evaluation at or before g (+300: PPO evaluates at rollout ends); NaN
    past its last evaluation, so that a mean curve ends where its shortest seed ends, as in the report."""
    if g > curve[-1][0] + 300:
        return np.nan
    return next((s for t, s in reversed(curve) if t <= g + 300), np.nan)


fig, axes = plt.subplots(1, 3, figsize=(16, 4.4))
for ax, (title, methods) in zip(axes, PANELS.items()):
    for key, label in methods:
        curves = []
        for d in sorted(glob.glob(str(RUNS / f"m2r-EdgeFollow-v0__{key}__s[0-9]"))):
            with open(Path(d) / "eval.csv") as f:
                rows = list(csv.DictReader(f))
            curves.append([(float(r["timesteps"]), float(r["score"])) for r in rows])
        if not curves:
            continue
        grid = np.arange(0, 30001 if "ppo" in key else 20001, 1000)
        vals = np.array([[value_at(c, g) for g in grid] for c in curves])
        m, sd = vals.mean(0), vals.std(0)
        ax.step(grid, m, where="post", label=f"{label} ({len(curves)} seeds)")
        ax.fill_between(grid, m - sd, m + sd, step="post", alpha=0.15)
    ax.axhline(1, ls="--", c="k", lw=0.8)
    ax.axhline(0, ls=":", c="k", lw=0.8)
    ax.set(title=title, xlabel="env steps", ylabel="expert-normalised score (mean ± std)", ylim=(-1, 1.2))
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(HERE / "study_curves.png", dpi=110)
print(HERE / "study_curves.png")
