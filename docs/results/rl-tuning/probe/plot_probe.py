"""Plot the plain-SB3 probe of the RL search (evals.txt: `tag (timesteps, return, score, seconds)`) to probe.png."""

import ast
import re
from collections import defaultdict
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = Path(__file__).parent
curves = defaultdict(list)
for line in (here / "evals.txt").read_text().splitlines():
    m = re.match(r"(\S+) (\(.*\))", line)
    if m:
        t, _, score, _ = ast.literal_eval(m.group(2))
        curves[m.group(1)].append((t, score))
fig, (ax_ppo, ax_sac) = plt.subplots(1, 2, figsize=(12, 4.5), dpi=100)
for tag, points in curves.items():
    ax = ax_sac if tag.lower().startswith("s") else ax_ppo
    xs, ys = zip(*points)
    ax.plot(xs, ys, marker="o", label=tag, linestyle="-" if "shape" in tag else "--")
for ax, name in ((ax_ppo, "PPO-state"), (ax_sac, "SAC-state")):
    ax.axhline(0, color="0.4", linewidth=0.8)
    ax.axhline(1, color="0.4", linewidth=0.8, linestyle="-.")
    ax.set_ylim(-3.5, 1.2)
    ax.set_xlabel("env steps")
    ax.set_ylabel("expert-normalised score")
    ax.set_title(f"EdgeFollow-v0, {name} (plain SB3 probe, seed 0)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="x-small")
fig.tight_layout()
fig.savefig(here / "probe.png")
