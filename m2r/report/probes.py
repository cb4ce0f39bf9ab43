"""Linear-probe tables of pretrained encoders (a study's ``kind: probes`` report).

Each encoder's probe (``m2r probe``: a ridge regression from its frozen features to the privileged state,
scored by R² on held-out episodes) is set against the random-init encoders probed on the same data, the same
held-out split, with the same architecture and feature stack (``m2r probe --random-init --init-seed S``): their
mean, spread and best, the difference to their mean, and whether the encoder beats every one of them. Encoders of
one probe grid and task are then summarised together (e.g. the pretraining seeds of one recipe).
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from m2r.settings import TERMS


@dataclass(frozen=True)
class Probe:
    """One probe result (``probe.json``) of a study: its grid, the encoder's name and what the probe wrote."""

    grid: str
    encoder: str
    result: Mapping[str, Any]

    @property
    def random_init(self) -> bool:
        return bool(self.result.get("random_init"))

    @property
    def env(self) -> str:
        return str(self.result.get("env_id", ""))

    @property
    def baseline_key(self) -> str:
        """What a random-init baseline shares with the encoder: data, held-out split, architecture and feature
        stack."""
        r = self.result
        return json.dumps([r.get("data"), r.get("split"), r.get("architecture"), r.get("feature_stack", 1)],
                          sort_keys=True)  # fmt: skip

    @property
    def mean_r2(self) -> float:
        return float(self.result["mean_r2"])

    @property
    def mean_r2_all(self) -> float:
        return float(self.result.get("mean_r2_all", self.result["mean_r2"]))


@dataclass(frozen=True)
class ProbeRow:
    """An encoder's probe beside the random-init encoders of its split."""

    probe: Probe
    randoms: tuple[Probe, ...]

    @property
    def random_means(self) -> np.ndarray:
        return np.array([r.mean_r2 for r in self.randoms], dtype=float)

    @property
    def above_random(self) -> float | None:
        """The encoder's mean R² minus the random encoders' mean (None without random encoders)."""
        return self.probe.mean_r2 - float(self.random_means.mean()) if self.randoms else None

    @property
    def above_random_all(self) -> float | None:
        """The same over every state field."""
        if not self.randoms:
            return None
        return self.probe.mean_r2_all - float(np.mean([r.mean_r2_all for r in self.randoms]))

    @property
    def beats_every_random(self) -> bool:
        return bool(self.randoms) and self.probe.mean_r2 > float(self.random_means.max())

    def field_best_random(self) -> dict[str, float]:
        """Each state field's best R² over the random encoders (NaN where every one is NaN)."""
        best: dict[str, float] = {}
        for r in self.randoms:
            for name, value in r.result.get("r2", {}).items():
                value = math.nan if value is None else float(value)
                if not math.isnan(value):
                    best[name] = max(best.get(name, -math.inf), value)
        return best

    def scored_fields_above(self) -> tuple[int, int] | None:
        """(scored fields where the encoder beats the best random encoder, scored fields)."""
        if not self.randoms:
            return None
        best, unscored = self.field_best_random(), self.probe.result.get("unscored", {})
        r2 = self.probe.result.get("r2", {})
        scored = [f for f in r2 if f not in unscored and f in best and r2[f] is not None]
        return sum(float(r2[f]) > best[f] for f in scored), len(scored)


def probe_rows(probes: Sequence[Probe]) -> list[ProbeRow]:
    """One row per encoder probe (in the given order), each with the random-init probes of its baseline key."""
    randoms: dict[str, list[Probe]] = {}
    for p in probes:
        if p.random_init:
            randoms.setdefault(p.baseline_key, []).append(p)
    return [ProbeRow(p, tuple(randoms.get(p.baseline_key, ()))) for p in probes if not p.random_init]


def task_name(env: str) -> str:
    """``m2r/EdgeFollow-v0`` -> ``EdgeFollow``."""
    return env.split("/")[-1].rsplit("-v", 1)[0]


def _f(value: float | None, digits: int, signed: bool = False) -> str:
    if value is None or math.isnan(value):
        return "–"
    return f"{value:+.{digits}f}" if signed else f"{value:.{digits}f}"


def _final(row: ProbeRow) -> Mapping[str, float]:
    return row.probe.result.get("pretraining", {}).get("final", {})


def _randoms_text(row: ProbeRow, digits: int) -> str:
    means = row.random_means
    if not len(means):
        return "–"
    spread = f" ± {means.std(ddof=1):.{digits}f}" if len(means) > 1 else ""
    return f"{means.mean():.{digits}f}{spread} ({means.min():.{digits}f}–{means.max():.{digits}f}), {len(means)}"


def _spread(values: Sequence[float], digits: int) -> str:
    if not values:
        return "–"
    spread = f" ± {np.std(values, ddof=1):.{digits}f}" if len(values) > 1 else ""
    return f"{np.mean(values):+.{digits}f}{spread}"


@dataclass(frozen=True)
class ProbeGroup:
    """The encoders of one probe grid on one task."""

    grid: str
    env: str
    rows: tuple[ProbeRow, ...]

    @property
    def compared(self) -> list[ProbeRow]:
        return [r for r in self.rows if r.randoms]


def probe_groups(rows: Sequence[ProbeRow]) -> list[ProbeGroup]:
    """The rows by (probe grid, task): task by task, each task's grids in the rows' order."""
    envs = list(dict.fromkeys(r.probe.env for r in rows))
    keys = sorted(dict.fromkeys((r.probe.grid, r.probe.env) for r in rows), key=lambda k: envs.index(k[1]))
    return [ProbeGroup(g, e, tuple(r for r in rows if (r.probe.grid, r.probe.env) == (g, e))) for g, e in keys]


def probes_markdown(rows: Sequence[ProbeRow], digits: int = 3) -> str:
    """Two tables: each encoder against the random encoders of its split, and each grid's encoders on a task.
    Without random encoders, only each encoder's own numbers (the first table's) and the per-field tables."""
    if not any(r.randoms for r in rows):
        return _encoders_table(rows, digits)
    lines = [
        "| grid | task | encoder | steps | val L_VV, L_TT, L_VT, L_TV | retrieval v→t / t→v | probe mean R² | "
        "random init: mean ± std (min–max), encoders | − random mean | scored fields above the best random | "
        "all fields: encoder / random mean |",
        "|---|---|---|---:|---|---|---:|---:|---:|---:|---:|",
    ]
    for row in rows:
        p = row.probe
        fields = row.scored_fields_above()
        rand_all = np.mean([r.mean_r2_all for r in row.randoms]) if row.randoms else None
        cells = [*_encoder_cells(row, digits), _randoms_text(row, digits), _f(row.above_random, digits, signed=True),
                 "–" if fields is None else f"{fields[0]} / {fields[1]}",
                 f"{_f(p.mean_r2_all, digits)} / {_f(rand_all, digits)}"]  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    lines += [
        "",
        "| grid | task | − random mean, per encoder | over encoders (mean ± std) | above every random encoder of "
        "its split | all fields: − random mean |",
        "|---|---|---|---:|---:|---:|",
    ]
    for group in probe_groups(rows):
        compared = group.compared
        if not compared:
            continue
        diffs = [float(r.above_random) for r in compared]  # type: ignore[arg-type]
        diffs_all = [float(r.above_random_all) for r in compared]  # type: ignore[arg-type]
        wins = sum(r.beats_every_random for r in compared)
        per = ", ".join(_f(d, digits, signed=True) for d in diffs)
        cells = [group.grid, task_name(group.env), per, _spread(diffs, digits), f"{wins} / {len(compared)}",
                 _spread(diffs_all, digits)]  # fmt: skip
        lines.append("| " + " | ".join(cells) + " |")
    lines += _field_tables(rows, digits)
    return "\n".join(lines) + "\n"


def _encoder_cells(row: ProbeRow, digits: int) -> list[str]:
    """Grid, task, encoder, pretraining steps, the four validation losses, retrieval and the probe mean R²."""
    p, final = row.probe, _final(row)
    losses = ", ".join(_f(final.get(f"val/loss_{t}"), 2) for t in TERMS) if final else "–"
    retrieval = f"{_f(final.get('val/retrieval_v2t'), 3)} / {_f(final.get('val/retrieval_t2v'), 3)}"
    steps = p.result.get("pretraining", {}).get("global_step")
    return [p.grid, task_name(p.env), p.encoder, "–" if steps is None else str(steps), losses,
            retrieval if final else "–", _f(p.mean_r2, digits)]  # fmt: skip


def _encoders_table(rows: Sequence[ProbeRow], digits: int) -> str:
    """Each encoder's pretraining and probe numbers and the per-field tables, for probes without random
    encoders."""
    lines = ["| grid | task | encoder | steps | val L_VV, L_TT, L_VT, L_TV | retrieval v→t / t→v | probe mean R² | "
             "all fields: mean R² |", "|---|---|---|---:|---|---|---:|---:|"]  # fmt: skip
    for row in rows:
        cells = [*_encoder_cells(row, digits), _f(row.probe.mean_r2_all, digits)]
        lines.append("| " + " | ".join(cells) + " |")
    lines += _field_tables(rows, digits)
    return "\n".join(lines) + "\n"


def _field_tables(rows: Sequence[ProbeRow], digits: int) -> list[str]:
    """Per task: each state field's R² for every encoder (bold: above the best random encoder of its split),
    the random encoders' mean and best over the task's splits, and the field's held-out std."""
    lines: list[str] = []
    for env in dict.fromkeys(r.probe.env for r in rows):
        here = [r for r in rows if r.probe.env == env]
        fields = list(dict.fromkeys(f for r in here for f in r.probe.result.get("r2", {})))
        if not fields:
            continue
        randoms = {id(p): p for r in here for p in r.randoms}.values()
        unscored = here[0].probe.result.get("unscored", {})
        std = here[0].probe.result.get("std", {})
        # probes scored on another dataset's frames (m2r probe --test-data): R² divides by different spreads
        moved = any(r.probe.result.get("test_data") for r in here)
        same_std = not moved or all(r.probe.result.get("std", {}) == std for r in here)
        bests = [r.field_best_random() for r in here]
        lines += ["", f"{task_name(env)}, R² per state field:", ""]
        with_random = bool(randoms)
        lines.append("| state field | held-out std | " + " | ".join(r.probe.encoder for r in here) +
                     (" | random init: mean | best |" if with_random else " |"))  # fmt: skip
        lines.append("|---|---:|" + "---:|" * (len(here) + 2 * with_random))
        for f in fields:
            shown = f"{std[f]:.3g}" if f in std and same_std else "–"
            cells = [f + (" (not in the mean)" if f in unscored else ""), shown]
            for r, best_of in zip(here, bests):
                value = r.probe.result.get("r2", {}).get(f)
                best = best_of.get(f)
                text = _f(None if value is None else float(value), digits)
                above = value is not None and best is not None and f not in unscored and float(value) > best
                cells.append(f"**{text}**" if above else text)
            if with_random:
                values = [float(v) for p in randoms if (v := p.result.get("r2", {}).get(f)) is not None]
                values = [v for v in values if not math.isnan(v)]
                cells += [_f(float(np.mean(values)), digits) if values else "–",
                          _f(max(values), digits) if values else "–"]  # fmt: skip
            lines.append("| " + " | ".join(cells) + " |")
        for reason in dict.fromkeys(unscored.values()):
            names = ", ".join(f for f, why in unscored.items() if why == reason)
            lines.append(f"\n- not in the mean: {names}: {reason}")
        if not same_std:
            lines += _error_table(env, here, fields, unscored)
    return lines


def probe_error(r2: Any, std: Any) -> float:
    """A probe's root-mean-square error on its held-out frames, in the field's units: std × √(1 − R²)."""
    if r2 is None or std is None or math.isnan(float(r2)):
        return math.nan
    return float(std) * math.sqrt(max(0.0, 1.0 - float(r2)))


def _error_table(env: str, rows: Sequence[ProbeRow], fields: Sequence[str], unscored: Mapping[str, str]) -> list[str]:
    """Each scored field's probe error per encoder: R² divides by the spread of the frames scored, so where the
    probes were scored on different frames (``m2r probe --test-data``) the errors are what compares."""
    lines = ["", f"{task_name(env)}, probe error per state field (held-out std × √(1 − R²), the field's units; "
             "the probes were scored on different frames):", "",
             "| state field | " + " | ".join(r.probe.encoder for r in rows) + " |",
             "|---|" + "---:|" * len(rows)]  # fmt: skip
    for f in fields:
        if f in unscored:
            continue
        errors = [probe_error(r.probe.result.get("r2", {}).get(f), r.probe.result.get("std", {}).get(f)) for r in rows]
        if all(math.isnan(e) for e in errors):  # a field the task holds fixed on these frames
            continue
        lines.append(f"| {f} | " + " | ".join("–" if math.isnan(e) else f"{e:.3g}" for e in errors) + " |")
    return lines


def probes_csv(rows: Sequence[ProbeRow]) -> str:
    """Per encoder and state field: its R², the random encoders' mean and best, and whether it is scored."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["grid", "task", "encoder", "field", "scored", "held_out_std", "r2", "random_mean_r2",
                     "random_best_r2", "random_encoders"])  # fmt: skip
    for row in rows:
        p = row.probe
        unscored, std = p.result.get("unscored", {}), p.result.get("std", {})
        best = row.field_best_random()
        for name, value in [*p.result.get("r2", {}).items(), ("mean", p.mean_r2), ("mean_all_fields", p.mean_r2_all)]:
            per_field = name not in ("mean", "mean_all_fields")
            randoms = [r.result.get("r2", {}).get(name) if per_field else
                       (r.mean_r2 if name == "mean" else r.mean_r2_all) for r in row.randoms]  # fmt: skip
            randoms = [float(v) for v in randoms if v is not None and not math.isnan(float(v))]
            writer.writerow([
                p.grid, p.env, p.encoder, name, int(name not in unscored) if per_field else "",
                f"{std[name]:.6g}" if per_field and name in std else "", _num(value),
                _num(np.mean(randoms)) if randoms else "", _num(best.get(name) if per_field else
                                                                  (max(randoms) if randoms else None)),
                len(row.randoms),
            ])  # fmt: skip
    return buf.getvalue()


def _num(value: Any) -> str:
    return "" if value is None or math.isnan(float(value)) else f"{float(value):.6f}"


def plot_probes(rows: Sequence[ProbeRow], path: str | Path) -> Path:
    """One panel per task: each encoder's probe mean R² (diamond) over its random-init encoders' (grey dots)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    envs = list(dict.fromkeys(r.probe.env for r in rows))
    height = max(3.4, 1.6 + 0.045 * max(len(r.probe.encoder) for r in rows))  # room for the slanted labels
    fig, axes = plt.subplots(1, len(envs), figsize=(max(3.6, 0.45 * max(
        sum(r.probe.env == e for r in rows) for e in envs)) * len(envs), height), squeeze=False)  # fmt: skip
    grids = list(dict.fromkeys(r.probe.grid for r in rows))
    colors = {g: matplotlib.colormaps["tab10"](i % 10) for i, g in enumerate(grids)}
    for ax, env in zip(axes[0], envs):
        here = [r for r in rows if r.probe.env == env]
        for x, row in enumerate(here):
            if row.randoms:
                ax.scatter([x] * len(row.randoms), row.random_means, color="grey", s=12, zorder=2)
            ax.scatter([x], [row.probe.mean_r2], color=colors[row.probe.grid], marker="D", s=28, zorder=3)
        ax.set_xticks(range(len(here)))
        ax.set_xticklabels([r.probe.encoder for r in here], rotation=60, ha="right", fontsize=6)
        ax.set_title(task_name(env), fontsize=9)
        ax.tick_params(axis="y", labelsize=7)
    axes[0][0].set_ylabel("probe mean R² (held out)", fontsize=8)
    handles = [plt.Line2D([], [], color=colors[g], marker="D", ls="", label=g) for g in grids]
    if any(r.randoms for r in rows):
        handles.append(plt.Line2D([], [], color="grey", marker=".", ls="", label="random init"))
    fig.legend(handles=handles, loc="upper center", ncol=min(len(handles), 5), fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)
    return path
