"""The report as Markdown (printed and ``report.md``) and CSV (``report.csv``, one row per task, method, milestone)."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping

from m2r.report.table import Efficiency, MethodResult, MilestoneValue, Report, TaskResult
from m2r.rl.algorithms import FAMILIES, find
from m2r.settings import LAMBDA_KEYS, M2CURLSettings

CSV_COLUMNS = (
    "env", "method", "algo", "mode", "obs_mode", *LAMBDA_KEYS, "runs", "in_progress", "seeds",
    "milestone", "at_timesteps", "clipped", "n_values", "mean_return", "std_return", "mean_score", "std_score",
    "provisional",
    "role", "reference", "reference_return", "reference_at", "steps_to_reach", "reached", "searched_to",
    "steps_provisional",
)  # fmt: skip
UNIFORM = tuple(M2CURLSettings().lambdas.values())  # the paper's λ (a method's lambdas is None for them)


def _references_by_family() -> str:
    """``M2CURL-SAC for the SAC family, M2CURL-PPO for PPO``: each family's default reference."""
    parts = []
    for family in FAMILIES.values():
        m2curl = find(family.name, augment=True, contrastive=True)
        if m2curl is not None:
            parts.append(f"{m2curl.display} for " + (family.display if parts else f"the {family.display} family"))
    return ", ".join(parts)


def fmt_steps(steps: int) -> str:
    """Env steps for people: ``950``, ``2.4k``, ``100k``, ``1.25M``."""
    if abs(steps) >= 1_000_000:
        return f"{steps / 1e6:.3g}M"
    if abs(steps) >= 1000:
        return f"{steps / 1e3:.3g}k"
    return str(steps)


def fmt_value(value: MilestoneValue, precision: int = 1) -> str:
    """``-31.0 ± 0.9``, with ``(at 2.4k)`` when clipped and ``(2/3 seeds)`` when some seed has no value."""
    if not value.values:
        return "n/a"
    text = f"{value.mean:.{precision}f} ± {value.std:.{precision}f}"
    if value.clipped:
        text += f" (at {fmt_steps(value.at)})"
    if len(value.values) < value.n_runs:
        text += f" ({len(value.values)}/{value.n_runs} seeds)"
    return text


def fmt_efficiency(eff: Efficiency | None) -> str:
    """``62k``, ``not reached (by 500k)``, or ``—`` when there is nothing to compare."""
    if eff is None:
        return "—"
    if eff.reached:
        text = fmt_steps(eff.steps)
    else:
        text = "not reached" + (f" (by {fmt_steps(eff.searched_to)})" if eff.searched_to is not None else "")
    return text + (" *" if eff.provisional else "")


def fmt_score(task: TaskResult, value: MilestoneValue) -> str:
    """``0.83 ± 0.05``: the expert-normalised score of a milestone value (``–`` when the env has none)."""
    score, scale = task.score(value.mean) if value.values else None, task.score_scale()
    return "–" if score is None or scale is None else f"{score:.2f} ± {value.std * scale:.2f}"


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    """A GitHub Markdown table with padded columns (readable as plain text too)."""
    widths = [max(len(str(c)) for c in col) for col in zip(header, *rows)]

    def line(cells: list[str]) -> str:
        return "| " + " | ".join(str(c).ljust(w) for c, w in zip(cells, widths)) + " |"

    return "\n".join([line(header), "|" + "|".join("-" * (w + 2) for w in widths) + "|", *map(line, rows)])


def _runs_cell(result: MethodResult) -> str:
    n, k = len(result.runs), result.n_in_progress
    return f"{n} ({k})" if k else str(n)


def _best(results: list[MethodResult], milestone: int) -> MethodResult | None:
    candidates = [r for r in results if r.values[milestone].values and not r.values[milestone].clipped]
    if len(results) < 2 or not candidates:
        return None
    return max(candidates, key=lambda r: r.values[milestone].mean)


def to_markdown(report: Report, precision: int = 1, images: Mapping[str, str] | None = None) -> str:
    """The report: returns at the milestones, sample efficiency, footnotes, notes and (optionally) curve images."""
    ms_names = [f"{fmt_steps(ms)} steps" for ms in report.milestones]
    ret_names = [name for ms in ms_names for name in (ms, f"score at {ms}")]
    ret_rows, eff_rows = [], []
    any_clipped = any_provisional = any_partial = False
    for task in report.tasks:
        best = {ms: _best(task.methods, ms) for ms in report.milestones}
        for result in task.methods:
            cells = []
            for ms in report.milestones:
                value = result.values[ms]
                text = fmt_value(value, precision)
                if best[ms] is result:
                    text = f"**{text}**"
                if value.provisional:
                    text += " *"
                any_clipped |= value.clipped
                any_provisional |= value.provisional
                any_partial |= 0 < len(value.values) < value.n_runs
                cells += [text, fmt_score(task, value)]
            ret_rows.append([task.name, result.label, _runs_cell(result), *cells])
            ref = task.references.get(result.method)
            if task.is_reference(result):
                targets = []
                for ms in report.milestones:
                    v = result.values[ms]
                    text = "n/a" if not v.values else f"target {v.mean:.{precision}f}"
                    if v.values and v.clipped:
                        text += f" (at {fmt_steps(v.at)})"
                    targets.append(text + (" *" if v.provisional else ""))
                eff_rows.append([task.name, result.label, "(reference)", *targets])
            else:
                effs = [task.efficiency.get((result.method, ms)) for ms in report.milestones]
                any_provisional |= any(e is not None and e.provisional for e in effs)
                eff_rows.append([task.name, result.label, ref.label if ref else "—", *map(fmt_efficiency, effs)])
    ref_text = (
        f"the reference {report.reference_label}" if report.reference_label
        else f"the M2CURL method of the same family ({_references_by_family()}) and of the same variant where there "
        "is one"
    )  # fmt: skip
    out = [
        "# m2r report",
        "",
        f"{len(report.runs)} run(s) on {len(report.tasks)} task(s). Evaluation return: mean ± std over seeds "
        "(std with ddof=0) of each run's value at the milestone, the value of a run at step t being its "
        "evaluation at the largest timesteps <= t. Bold: the best mean of the task at that milestone "
        "(among values that are not clipped). Score: the expert-normalised score (R - R_zero) / "
        "(R_expert - R_zero) of the mean (0: the zero action, 1: the scripted expert; `m2r baselines`), "
        "± the std in score units.",
        "",
        "## Evaluation return",
        "",
        markdown_table(["task", "method", "runs (in progress)", *ret_names], ret_rows),
        "",
        "## Sample efficiency: env steps to reach the reference's return at each milestone",
        "",
        f"Reference: {ref_text}; its row gives the target (its mean return at the milestone). Each other "
        "method: the first evaluation step at which its mean-over-seeds curve reaches the target, or "
        '"not reached (by X)" when it never does up to X, the last step all its seeds have evaluated. '
        "The step may be larger than the milestone.",
        "",
        markdown_table(["task", "method", "reference", *ms_names], eff_rows),
        "",
    ]
    foot = []
    if any_clipped:
        foot.append(
            "(at X): some seed has not trained up to the milestone; every seed is read at X, the last "
            "evaluation step that every such seed has."
        )
    if any_partial:
        foot.append("(k/n seeds): only k of the n seeds have an evaluation at or before that step.")
    if any_provisional:
        foot.append(
            '*: runs still in progress (status.json missing or not "done") have not evaluated up to the '
            "milestone yet; the number may change."
        )
    if foot:
        out += [*(f"- {f}" for f in foot), ""]
    if report.notes:
        out += ["## Notes", "", *(f"- {n}" for n in report.notes), ""]
    if images:
        out += ["## Learning curves", ""]
        for task in report.tasks:
            if task.env in images:
                out += [f"![{task.name}]({images[task.env]})", ""]
    return "\n".join(out)


def _num(x: float | None) -> str:
    return "" if x is None or (isinstance(x, float) and math.isnan(x)) else repr(float(x))


def to_csv(report: Report) -> str:
    """One row per task, method and milestone with the raw numbers of both tables."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for task in report.tasks:
        for result in task.methods:
            m = result.method
            lambdas = ["" for _ in LAMBDA_KEYS] if not m.is_m2curl else [_num(x) for x in (m.lambdas or UNIFORM)]
            is_ref = task.is_reference(result)
            ref = result if is_ref else task.references.get(m)
            for ms in report.milestones:
                v = result.values[ms]
                eff = task.efficiency.get((m, ms))
                rv = ref.values[ms] if ref is not None else None
                has_rv = rv is not None and bool(rv.values)
                row = [task.env, result.label, m.algo, m.mode, m.obs_mode, *lambdas, len(result.runs),
                       result.n_in_progress, " ".join(str(r.seed) for r in result.runs), ms, v.at, v.clipped,
                       len(v.values), _num(v.mean), _num(v.std)]  # fmt: skip
                scale = task.score_scale()
                row += [_num(task.score(v.mean)), _num(None if scale is None else v.std * scale), v.provisional]
                row += [
                    "reference" if is_ref else "baseline" if ref is not None else "",
                    ref.label if ref is not None else "",
                    _num(rv.mean) if has_rv else "",
                    rv.at if has_rv else "",
                ]
                if eff is None:
                    row += ["", "", "", ""]
                else:
                    row += [eff.steps if eff.reached else "", eff.reached, eff.searched_to, eff.provisional]
                writer.writerow(row)
    return buf.getvalue()
