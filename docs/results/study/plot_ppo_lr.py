"""The pixel PPO methods to 100k, every seed of each variant: on EdgeFollow constant against linearly decaying
learning rate and against a KL cap (docs/study.md, "A decaying learning rate does not stop the drops"), on
SurfaceFollowVert the preset's constant rate, on ObjectPush the KL cap 0.02; with --steps 500000 the runs of the
500k variants; with --obs-mode the runs of that observation mode (default visuotactile).

    python docs/results/study/plot_ppo_lr.py    # studies/edge_follow/runs -> ppo_lr_100k.png here
    python docs/results/study/plot_ppo_lr.py --task surface_follow_vert --out ppo_100k_surface_follow_vert.png
    python docs/results/study/plot_ppo_lr.py --task object_push --out ppo_100k_object_push.png
    python docs/results/study/plot_ppo_lr.py --task object_push --steps 500000 --out ppo_500k_object_push.png
    python docs/results/study/plot_ppo_lr.py --task object_push --obs-mode visuotactile_and_feature \
      --out ppo_100k_object_push_feature.png
"""

import argparse
import glob
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from m2r.report import load_run
from m2r.scores import normalized_score, reference_returns

HERE = Path(__file__).resolve().parent
METHODS = [("m2curl_ppo__joint", "M2CURL-PPO (joint)"), ("rad_ppo__scratch", "RAD-PPO"), ("ppo__scratch", "PPO")]
VARIANTS = [  # run-folder variant, label, colour; a variant with no run folder is left out
    ("100k", "constant 3e-4", "tab:blue"),
    ("100k-linear-lr", "linear 3e-4 → 0 at 100k", "tab:orange"),
    ("100k-target-kl-0.1", "target_kl 0.1", "tab:green"),
    ("100k-target-kl-0.02", "target_kl 0.02 (RAD/M2CURL: unfixed)", "tab:red"),
    ("100k-target-kl-0.02-rollout-kl", "target_kl 0.02, fixed (rollout KL)", "tab:purple"),
    ("500k-target-kl-0.02", "target_kl 0.02", "tab:red"),
    ("500k-target-kl-0.02-rollout-kl", "target_kl 0.02, fixed (rollout KL)", "tab:purple"),
]

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--task", default="edge_follow", help="a study of studies/ (default: edge_follow)")
parser.add_argument("--out", default="ppo_lr_100k.png", help="file name, written next to this script")
parser.add_argument("--steps", type=int, default=100_000, help="the variants of this budget (100000 or 500000)")
parser.add_argument("--obs-mode", default="visuotactile", help="the runs' observation mode (default: visuotactile)")
args = parser.parse_args()
runs_dir = HERE.parents[2] / "studies" / args.task / "runs"  # <grid>/<run>__s<seed>__<steps>-<digest>
lowest, env = -0.2, args.task
fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), sharey=True)
for ax, (key, title) in zip(axes, METHODS):
    for variant, label, colour in (v for v in VARIANTS if v[0].startswith(f"{args.steps // 1000}k")):
        paths = sorted(glob.glob(str(runs_dir / "*" / f"m2r-*__{key}__{args.obs_mode}__{variant}__s[0-9]__*")))
        for i, path in enumerate(paths):
            run = load_run(Path(path))
            score = normalized_score(run.returns, reference_returns(run.env))
            lowest, env = min(lowest, float(score.min())), run.env
            seeds = ", ".join(re.search(r"__(s[0-9])__", Path(p).name).group(1) for p in paths)
            ax.plot(run.timesteps, score, "o-", ms=3, lw=1, c=colour, alpha=0.8,
                    label=f"{label} ({seeds})" if i == 0 else None)  # fmt: skip
    ax.axhline(1, ls="--", c="k", lw=0.8)
    ax.axhline(0.9, ls=":", c="grey", lw=0.8)
    ax.axhline(0, ls=":", c="k", lw=0.8)
    ax.set(title=title, xlabel="env steps", xlim=(0, args.steps * 1.02))
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(alpha=0.3)
axes[0].set_ylim(max(lowest - 0.1, -2.0), 1.2)
axes[0].set_ylabel("expert-normalised score, each seed (10 episodes)")
fig.suptitle(env if args.obs_mode == "visuotactile" else f"{env}, {args.obs_mode}")
fig.tight_layout()
fig.savefig(HERE / args.out, dpi=110)
print(HERE / args.out)
