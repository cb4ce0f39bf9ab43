"""The study's four panels (docs/study.md): PPO family, SAC on frozen encoders, the SAC family at batch 64 and the
paper's ablation on joint M2CURL-SAC, EdgeFollow, score vs env steps.

    python docs/results/study/plot_study.py    # reads studies/edge_follow/runs, writes study_curves.png here
"""

import glob
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from m2r.report import load_run, mean_curve
from m2r.scores import normalized_score, reference_returns

HERE = Path(__file__).resolve().parent
RUNS = HERE.parents[2] / "studies" / "edge_follow" / "runs"  # <grid>/<run>__s<seed>__<steps>...-<digest>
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
    "The paper's ablation on joint M2CURL-SAC, batch 64": [
        ("m2curl_sac__joint__visuotactile__batch-64", "all four terms"),
        ("m2curl_sac__joint__visuotactile__batch-64-intra-only", "intra-only (λ_vt = λ_tv = 0)"),
        ("m2curl_sac__joint__visuotactile__batch-64-inter-only", "inter-only (λ_vv = λ_tt = 0)"),
        ("rad_sac__scratch__visuotactile__batch-64", "RAD-SAC (no term)"),
    ],
}


fig, axes = plt.subplots(2, 2, figsize=(13, 8.8))
for ax, (title, methods) in zip(axes.flat, PANELS.items()):
    for key, label in methods:
        runs = [load_run(Path(d)) for d in sorted(glob.glob(str(RUNS / "*" / f"m2r-EdgeFollow-v0__{key}__s[0-9]__*")))]
        if not runs:
            continue
        # the report's mean curve: every seed held at its last evaluation, up to where the shortest seed ends
        curve = mean_curve(runs)
        zero, expert = reference_returns(runs[0].env)
        m, sd = normalized_score(curve.mean, (zero, expert)), curve.std / (expert - zero)
        ax.step(curve.timesteps, m, where="post", label=f"{label} ({len(runs)} seeds)")
        ax.fill_between(curve.timesteps, m - sd, m + sd, step="post", alpha=0.15)
    ax.set_xlim(0, 30_000 if "PPO" in title else 20_000)
    ax.axhline(1, ls="--", c="k", lw=0.8)
    ax.axhline(0, ls=":", c="k", lw=0.8)
    ax.set(title=title, xlabel="env steps", ylabel="expert-normalised score (mean ± std)", ylim=(-1, 1.2))
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(HERE / "study_curves.png", dpi=110)
print(HERE / "study_curves.png")
