"""Tables and curves of pretraining runs: ``python -m m2r.pretrain.results RESULTS_DIR OUT_DIR``.

``RESULTS_DIR`` holds ``<task>/<variant>/`` run folders of ``m2r pretrain`` (each with its
``csv/version_*/metrics.csv``, ``summary.json`` and, if probed, ``probe.json``) and optionally
``<task>/random*.probe.json`` (``m2r probe --random-init``, one file per ``--init-seed``: the
random-init row is their mean, with the spread over seeds). The probe's mean R² is over its scored
fields (the env's ``unscored_state`` left out, marked in the per-field table); the table gives the
mean over every field beside it. Writes ``pretrain_results.md`` and
``pretrain_curves.png`` (validation loss terms and retrieval accuracy against steps).

``python -m m2r.pretrain.results --seeds SEEDS_DIR OUT_DIR`` compares pretraining seeds instead:
``SEEDS_DIR`` holds ``<task>/seed<S>.probe.json`` (the run pretrained with ``--seed S``, probed on
its own split) and ``<task>/seed<S>.random<I>.probe.json`` (``--random-init --init-seed I`` on
that split); writes ``seed_results.md`` and ``seed_results.png``.
"""

from __future__ import annotations

import csv
import json
import math
import sys
import warnings
from pathlib import Path

import numpy as np

from m2r.settings import TERMS

VARIANTS = {"m2curl": "M2CURL (all four terms)", "intra": "intra only", "inter": "inter only", "random": "random init"}


def read_metrics(run: Path) -> list[dict[str, float]]:
    """All rows of a run's CSV logs (every ``version_*``, in order), numbers only."""
    rows = []
    for path in sorted((run / "csv").glob("version_*/metrics.csv"), key=lambda p: int(p.parent.name[8:])):
        for row in csv.DictReader(path.open()):
            rows.append({k: float(v) for k, v in row.items() if v not in ("", None)})
    return rows


def _json(path: Path) -> dict:
    return json.loads(path.read_text()) if path.is_file() else {}


def _fmt(value: float | None, digits: int = 3) -> str:
    return "–" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}f}"


def variants(task: Path) -> list[str]:
    """The task's run folders: the known variants first, then any other (e.g. a longer run), and random."""
    runs = {p.name for p in task.iterdir() if (p / "summary.json").is_file()}
    known = [v for v in VARIANTS if v in runs]
    return [*known, *sorted(runs - set(known)), "random"]


def random_probes(task: Path) -> dict:
    """The task's random-init probes (one per init seed) as one: per-field mean, mean R² mean and spread."""
    runs = [_json(p) for p in sorted(task.glob("random*.probe.json"))]
    runs = [r for r in runs if r.get("r2")]
    if not runs:
        return {}
    means = np.array([r["mean_r2"] for r in runs], dtype=float)
    means_all = np.array([r.get("mean_r2_all", r["mean_r2"]) for r in runs], dtype=float)
    fields = list(runs[0]["r2"])
    per_field = np.array([[r["r2"].get(f, math.nan) for f in fields] for r in runs], dtype=float)
    with warnings.catch_warnings():  # fields that are constant in the data have NaN R² for every seed
        warnings.simplefilter("ignore", RuntimeWarning)
        return {
            "mean_r2": float(means.mean()),
            "mean_r2_all": float(means_all.mean()),
            "mean_r2_std": float(means.std(ddof=1)) if len(runs) > 1 else math.nan,
            "mean_r2_all_std": float(means_all.std(ddof=1)) if len(runs) > 1 else math.nan,
            "unscored": runs[0].get("unscored", {}),
            "seeds": len(runs),
            "r2": dict(zip(fields, np.nanmean(per_field, axis=0).tolist())),
            "r2_max": dict(zip(fields, np.nanmax(per_field, axis=0).tolist())),
        }


def tables(results: Path) -> str:
    """Markdown: per task, final validation metrics and probe R² of each variant."""
    lines = []
    for task in sorted(p for p in results.iterdir() if p.is_dir()):
        names = variants(task)
        probes = {v: _json(task / v / "probe.json") for v in names if v != "random"}
        probes["random"] = rand = random_probes(task)
        lines += [f"### {task.name}", ""]
        lines += [
            "| encoder | L_VV | L_TT | L_VT | L_TV | retrieval v→t | retrieval t→v | probe mean R² | all fields |",
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
        ]
        chance = None
        for variant in names:
            label = VARIANTS.get(variant, variant)
            final = _json(task / variant / "summary.json").get("final", {})
            if variant == "random":  # the step-0 validation of the M2CURL run is the random encoder
                final = _json(task / "m2curl" / "summary.json").get("initial", {})
            chance = final.get("val/retrieval_chance", chance)
            cells = [_fmt(final.get(f"val/loss_{t}")) for t in TERMS]
            cells += [_fmt(final.get("val/retrieval_v2t")), _fmt(final.get("val/retrieval_t2v"))]
            probe = probes[variant]
            cells += [_fmt(probe.get("mean_r2")), _fmt(probe.get("mean_r2_all", probe.get("mean_r2")))]
            if variant == "random" and rand.get("seeds", 0) > 1:
                label = f"random init (mean of {rand['seeds']} init seeds)"
                cells[-2] += f" ± {_fmt(rand['mean_r2_std'])}"
                cells[-1] += f" ± {_fmt(rand['mean_r2_all_std'])}"
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
        lines += ["", f"Retrieval chance: {_fmt(chance)} (1 / held-out batch size).", ""]
        fields = next((list(p["r2"]) for p in probes.values() if p.get("r2")), [])
        unscored = next((p["unscored"] for p in probes.values() if p.get("unscored")), {})
        if fields:
            # every probe of a task scores the same held-out frames: any one's std serves
            std = next((p["std"] for p in probes.values() if p.get("std")), None)
            header = [VARIANTS.get(v, v) for v in probes if v != "random"] + ["random init (seed mean)", "best seed"]
            header = ["held-out std"] * (std is not None) + header
            lines += ["| state field | " + " | ".join(header) + " |"]
            lines += ["|---|" + "---:|" * len(header)]
            for f in fields:
                cells = [_fmt(p.get("r2", {}).get(f)) for p in probes.values()] + [_fmt(rand.get("r2_max", {}).get(f))]
                if std is not None:
                    cells.insert(0, f"{std.get(f, math.nan):.3g}")
                mark = " (not in the mean)" if f in unscored else ""
                lines.append(f"| {f}{mark} | " + " | ".join(cells) + " |")
            lines.append("")
            for reason in dict.fromkeys(unscored.values()):
                names = ", ".join(f for f, why in unscored.items() if why == reason)
                lines.append(f"- not in the mean: {names}: {reason}")
            best = rand.get("r2_max", {})
            scored = [f for f in fields if f not in unscored and not math.isnan(best.get(f, math.nan))]
            for v in probes:
                if v == "random" or not probes[v].get("r2"):
                    continue
                above = [f for f in scored if probes[v]["r2"].get(f, -math.inf) > best[f]]
                label = VARIANTS.get(v, v)
                lines.append(
                    f"- {label}: above the best random init seed on {len(above)} of {len(scored)} scored fields"
                )
            lines.append("")
    return "\n".join(lines)


def plot(results: Path, out: Path) -> None:
    """Validation loss terms and mean retrieval accuracy against steps; one row per task."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = sorted(p for p in results.iterdir() if p.is_dir())
    keys = [*(f"val/loss_{t}" for t in TERMS), "val/retrieval"]
    titles = [*(f"L_{t.upper()} (val)" for t in TERMS), "retrieval top-1 (val)"]
    fig, axes = plt.subplots(len(tasks), len(keys), figsize=(3.2 * len(keys), 2.6 * len(tasks)), squeeze=False)
    colors = {"m2curl": "tab:blue", "intra": "tab:orange", "inter": "tab:green"}
    extra = iter(["tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan"])
    for task in tasks:
        for v in variants(task)[:-1]:
            colors.setdefault(v, next(extra, "black"))
    for row, task in zip(axes, tasks):
        for variant, color in colors.items():
            rows = [r for r in read_metrics(task / variant) if "val/loss" in r]
            for ax, key in zip(row, keys):
                pts = [(r["step"], r[key]) for r in rows if key in r]
                if pts:
                    known = variant in VARIANTS  # other runs dashed, underneath (a resumed run repeats its start)
                    ax.plot(*zip(*pts), marker=".", color=color, ls="-" if known else "--", zorder=3 if known else 2)
            chance = next((r["val/retrieval_chance"] for r in rows if "val/retrieval_chance" in r), None)
            if chance is not None:
                row[-1].axhline(chance, color="grey", lw=0.8, ls="--")
        row[0].set_ylabel(task.name)
        for ax, title in zip(row, titles):
            ax.set_title(title, fontsize=9)
            ax.set_xlabel("step", fontsize=8)
            ax.tick_params(labelsize=7)
    handles = [
        plt.Line2D([], [], color=c, marker=".", ls="-" if v in VARIANTS else "--", label=VARIANTS.get(v, v))
        for v, c in colors.items()
    ]
    handles.append(plt.Line2D([], [], color="grey", lw=0.8, ls="--", label="chance"))
    fig.legend(handles=handles, loc="upper center", ncol=len(handles), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def seed_runs(task: Path) -> dict[int, tuple[dict, list[dict]]]:
    """``{pretraining seed: (its probe, the random-init probes on its split)}`` from a task folder of
    ``seed<S>.probe.json`` and ``seed<S>.random<I>.probe.json`` files."""
    runs = {}
    for path in task.glob("seed*.probe.json"):
        name = path.name.removesuffix(".probe.json")[4:]
        if name.isdigit():
            randoms = [_json(p) for p in sorted(task.glob(f"seed{name}.random*.probe.json"))]
            runs[int(name)] = (_json(path), [r for r in randoms if r.get("r2")])
    return dict(sorted(runs.items()))


def seed_tables(results: Path) -> str:
    """Markdown: per task and pretraining seed, the probe's mean R² against the random encoders'."""
    lines = []
    for task in sorted(p for p in results.iterdir() if p.is_dir()):
        runs = {s: r for s, r in seed_runs(task).items() if r[1]}
        if not runs:
            continue
        lines += [f"### {task.name}", ""]
        lines += [
            "| pretraining seed (= split seed) | M2CURL mean R² | random init: mean ± std (min–max) | "
            "M2CURL − random mean | M2CURL − best random | all fields: M2CURL / random mean |",
            "|---|---:|---:|---:|---:|---:|",
        ]
        diffs, wins = [], 0
        for seed, (probe, randoms) in runs.items():
            rand = np.array([r["mean_r2"] for r in randoms])
            rand_all = np.mean([r.get("mean_r2_all", r["mean_r2"]) for r in randoms])
            diffs.append(probe["mean_r2"] - rand.mean())
            wins += bool(probe["mean_r2"] > rand.max())
            std = rand.std(ddof=1) if len(rand) > 1 else math.nan
            spread = f"{rand.mean():.3f} ± {std:.3f} ({rand.min():.3f}–{rand.max():.3f})"
            scored = [_fmt(probe["mean_r2"]), spread, f"{diffs[-1]:+.3f}", f"{probe['mean_r2'] - rand.max():+.3f}"]
            every = f"{_fmt(probe.get('mean_r2_all', probe['mean_r2']))} / {_fmt(rand_all)}"
            lines.append("| " + " | ".join([str(seed), *scored, every]) + " |")
        spread = f" ± {np.std(diffs, ddof=1):.3f}" if len(diffs) > 1 else ""
        lines += ["", f"- M2CURL − random mean over {len(diffs)} pretraining seeds: {np.mean(diffs):+.3f}{spread}; "
                      f"above every random encoder of its split in {wins} of {len(diffs)}", ""]  # fmt: skip
    return "\n".join(lines)


def plot_seeds(results: Path, out: Path) -> None:
    """Per task: each pretraining seed's probe mean R² (dot) over its random encoders' (grey)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tasks = [(t, seed_runs(t)) for t in sorted(p for p in results.iterdir() if p.is_dir())]
    tasks = [(t, runs) for t, runs in tasks if runs]
    fig, axes = plt.subplots(1, len(tasks), figsize=(3.6 * len(tasks), 3.0), squeeze=False)
    for ax, (task, runs) in zip(axes[0], tasks):
        for seed, (probe, randoms) in runs.items():
            rand = [r["mean_r2"] for r in randoms]
            ax.scatter([seed] * len(rand), rand, color="grey", s=14, label="random init" if seed == min(runs) else None)
            ax.scatter([seed], [probe["mean_r2"]], color="tab:blue", marker="D", s=30,
                       label="M2CURL" if seed == min(runs) else None)  # fmt: skip
        ax.set_title(task.name, fontsize=9)
        ax.set_xlabel("pretraining seed", fontsize=8)
        ax.set_xticks(list(runs))
        ax.tick_params(labelsize=7)
    axes[0][0].set_ylabel("probe mean R² (held out)", fontsize=8)
    fig.legend(*axes[0][0].get_legend_handles_labels(), loc="upper center", ncol=2, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.93))  # the legend above the panels covers no point
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    seeds = bool(argv) and argv[0] == "--seeds"
    argv = argv[seeds:]
    if len(argv) != 2:
        print(__doc__)
        return 2
    results, out = Path(argv[0]), Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    name, image = ("seed_results.md", "seed_results.png") if seeds else ("pretrain_results.md", "pretrain_curves.png")
    (out / name).write_text(seed_tables(results) if seeds else tables(results))
    (plot_seeds if seeds else plot)(results, out / image)
    print(f"wrote {out / name} and {out / image}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
