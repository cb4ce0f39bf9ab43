"""The pixel PPO methods to 100k on EdgeFollow, constant against linearly decaying learning rate, every seed
(docs/study.md, "Why PPO drops after 50k").

    python docs/results/study/plot_ppo_lr.py    # reads docs/results/rl/edge_follow, writes ppo_lr_100k.png here
"""

import glob
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from m2r.report import load_run
from m2r.scores import normalized_score, reference_returns

HERE = Path(__file__).parent
RUNS = HERE.parent / "rl" / "edge_follow"
METHODS = [("m2curl_ppo__joint", "M2CURL-PPO (joint)"), ("rad_ppo__scratch", "RAD-PPO"), ("ppo__scratch", "PPO")]
VARIANTS = [("100k", "constant 3e-4", "tab:blue"), ("100k-linear-lr", "linear 3e-4 → 0 at 100k", "tab:orange")]

fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), sharey=True)
for ax, (key, title) in zip(axes, METHODS):
    for variant, label, colour in VARIANTS:
        paths = sorted(glob.glob(str(RUNS / f"m2r-EdgeFollow-v0__{key}__visuotactile__{variant}__s[0-9]")))
        for i, path in enumerate(paths):
            run = load_run(Path(path))
            score = normalized_score(run.returns, reference_returns(run.env))
            ax.plot(run.timesteps, score, "o-", ms=3, lw=1, c=colour, alpha=0.8,
                    label=f"{label} ({len(paths)} seeds)" if i == 0 else None)  # fmt: skip
    ax.axhline(1, ls="--", c="k", lw=0.8)
    ax.axhline(0.9, ls=":", c="grey", lw=0.8)
    ax.axhline(0, ls=":", c="k", lw=0.8)
    ax.set(title=title, xlabel="env steps", xlim=(0, 102_000), ylim=(-2, 1.2))
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(alpha=0.3)
axes[0].set_ylabel("expert-normalised score, each seed (10 episodes)")
fig.tight_layout()
fig.savefig(HERE / "ppo_lr_100k.png", dpi=110)
print(HERE / "ppo_lr_100k.png")
