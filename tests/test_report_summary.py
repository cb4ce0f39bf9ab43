"""The study summary: scores at budgets with bootstrap CIs over seeds, the fixed final evaluation, the paper."""

from __future__ import annotations

import struct

import numpy as np
import pytest
from test_report import EDGE, make_run

from m2r.report import load_runs
from m2r.report.summary import (
    cell,
    comparisons,
    comparisons_markdown,
    paper_table,
    runs_csv,
    runs_markdown,
    summarise,
    summary_csv,
    summary_markdown,
)
from m2r.report.summary_plots import plot_runs, plot_summary, run_panels
from m2r.scores import expert_score, reference_returns

SFV = "m2r/SurfaceFollowVert-v0"
ZERO, EXPERT = reference_returns(EDGE)


def _ret(score: float) -> float:
    return ZERO + score * (EXPERT - ZERO)


def test_a_cell_is_the_seed_mean_with_a_bootstrap_interval_that_repeats() -> None:
    c = cell([0.2, 0.5, 0.8])
    assert c.mean == pytest.approx(0.5) and c.n == 3
    assert 0.2 - 1e-9 <= c.low < c.mean < c.high <= 0.8 + 1e-9
    assert cell([0.2, 0.5, 0.8]) == c  # a fixed bootstrap seed: the same table every time
    assert cell([0.4]).text() == "0.40 (1)" and cell([]) is None and cell([None, float("nan")]) is None
    assert c.text() == f"0.50 [{c.low:.2f}, {c.high:.2f}] (3)"


def test_summary_rows_read_budgets_final_episodes_and_the_paper(tmp_path) -> None:
    for seed, scores in enumerate([(0.1, 0.6, 0.9), (0.3, 0.7, 0.95), (0.2, 0.8, 1.0)]):
        run = make_run(tmp_path, f"m2curl_s{seed}", [0, 10_000, 20_000], [_ret(s) for s in scores],
                       algo="m2curl_sac", seed=seed, steps=20_000)  # fmt: skip
        (run / "eval_50_episodes.csv").write_text(
            "timesteps,episode,return,length,success\n"
            + "".join(f"20000,{i},{_ret(0.5 + 0.1 * seed)},200,0\n" for i in range(50))
        )
    make_run(tmp_path, "sac_s0", [0, 10_000], [_ret(0.0), _ret(0.4)], algo="sac", steps=10_000)
    rows = summarise(load_runs([tmp_path]).runs, [10_000, 20_000, 100_000])
    m2curl = next(r for r in rows if r.method.algo == "m2curl_sac")
    assert m2curl.cells[10_000].mean == pytest.approx(0.7) and m2curl.cells[20_000].mean == pytest.approx(0.95)
    assert m2curl.cells[100_000] is None  # no seed trained that far
    assert m2curl.final.mean == pytest.approx(0.6) and m2curl.final.n == 3
    assert m2curl.paper["100k"] == pytest.approx(expert_score(EDGE, -31.0))  # the paper's -31.0 on m2r's scale
    sac = next(r for r in rows if r.method.algo == "sac")
    assert sac.cells[20_000] is None and sac.final is None and sac.cells[10_000].n == 1
    md = summary_markdown(rows, [10_000, 20_000, 100_000])
    assert "| EdgeFollow-v0 | M2CURL-SAC (joint) | 0.70 [" in md and "paper 500k" in md
    assert summary_csv(rows, [10_000]).splitlines()[0].startswith("task,method,10k_mean,10k_low,10k_high,10k_seeds")
    png = plot_summary(rows, tmp_path / "summary.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert plot_summary(rows, tmp_path / "again.png").read_bytes() == png.read_bytes()


def _rad_sac_and_sac(tmp_path, rad_sac: list[float], sac: list[float]) -> list:
    """The summary rows at 10k of RAD-SAC and SAC runs, one per seed, scoring these at 10k."""
    for seed, (a, b) in enumerate(zip(rad_sac, sac)):
        make_run(tmp_path, f"a{seed}", [0, 10_000], [_ret(0), _ret(a)], algo="rad_sac", seed=seed, steps=10_000)
        make_run(tmp_path, f"b{seed}", [0, 10_000], [_ret(0), _ret(b)], algo="sac", seed=seed, steps=10_000)
    return summarise(load_runs([tmp_path]).runs, [10_000])


def test_comparisons_give_mean_iqm_and_probability_of_improvement(tmp_path) -> None:
    rows = _rad_sac_and_sac(tmp_path, [0.9, 0.91, 0.92], [0.1, 0.11, 0.12])
    [result] = comparisons(rows, [("RAD-SAC", "SAC")], budget=10_000)
    assert result["mean"][0] == pytest.approx(0.91) and result["other_mean"][0] == pytest.approx(0.11)
    assert result["p_improvement"][0] == pytest.approx(1.0)  # every RAD-SAC seed beats every SAC seed
    assert "| RAD-SAC | SAC | at 10k | EdgeFollow-v0 | 0.91 [" in comparisons_markdown([result])


def test_the_paper_table_covers_three_tasks_and_eight_methods() -> None:
    table = paper_table()
    assert len(table) == 3 and all(len(m) == 8 for m in table.values())
    assert all(np.isfinite(v) for m in table.values() for b in m.values() for v in b.values())


def test_comparisons_repeat_whatever_numpy_s_global_generator_holds(tmp_path) -> None:
    """rliable's bootstraps draw from NumPy's global generator: the summary seeds it per pair and puts it back."""
    rows = _rad_sac_and_sac(tmp_path, [0.5, 0.7, 0.9], [0.4, 0.65, 0.9])
    np.random.seed(1)
    first = comparisons_markdown(comparisons(rows, [("RAD-SAC", "SAC")], budget=10_000))
    after = np.random.random()
    np.random.seed(2)
    np.random.random(17)
    assert comparisons_markdown(comparisons(rows, [("RAD-SAC", "SAC")], budget=10_000)) == first
    np.random.seed(1)
    comparisons(rows, [("RAD-SAC", "SAC")], budget=10_000)
    assert np.random.random() == after  # the caller's generator is left where it was


def test_a_comparison_leaves_out_the_tasks_where_either_method_has_no_score(tmp_path) -> None:
    for seed in range(2):
        for env in (EDGE, "m2r/SurfaceFollowVert-v0"):
            steps = [0, 10_000, 20_000] if env == EDGE else [0, 10_000]  # SurfaceFollowVert's runs stop at 10k
            scores = [(0, 0.6, 0.9), (0, 0.3, 0.5)]
            for name, algo, s in (("a", "rad_sac", scores[0]), ("b", "sac", scores[1])):
                make_run(tmp_path, f"{name}{seed}{env[4:8]}", steps, [_ret(x) for x in s[: len(steps)]], env=env,
                         algo=algo, seed=seed, steps=steps[-1])  # fmt: skip
    rows = summarise(load_runs([tmp_path]).runs, [10_000, 20_000])
    [both] = comparisons(rows, [("RAD-SAC", "SAC")], budget=10_000)
    assert both["tasks"] == ["EdgeFollow-v0", "SurfaceFollowVert-v0"]
    [edge] = comparisons(rows, [("RAD-SAC", "SAC")], budget=20_000)
    assert edge["tasks"] == ["EdgeFollow-v0"] and edge["mean"][0] == pytest.approx(0.9)
    assert comparisons(rows, [("RAD-SAC", "SAC")], budget=None) == []  # no final evaluation anywhere


def test_a_summary_report_refuses_a_comparison_it_cannot_make(tmp_path, monkeypatch) -> None:
    import m2r.study.report as study_report
    from m2r.study.report_spec import Comparison, ReportSpec
    from m2r.study.spec import Study, StudyError

    for seed in range(2):
        make_run(tmp_path / "runs", f"a{seed}", [0, 10_000], [_ret(0), _ret(0.6)], algo="rad_sac", seed=seed,
                 steps=10_000)  # fmt: skip
        make_run(tmp_path / "runs", f"b{seed}", [0, 10_000], [_ret(0), _ret(0.3)], algo="sac", seed=seed,
                 steps=10_000)  # fmt: skip
    monkeypatch.setattr(study_report, "_summary_runs", lambda study, spec: load_runs([tmp_path / "runs"]).runs)
    study = Study("s", tmp_path / "s.yaml", tmp_path / "out", 1, [])

    def spec(*compare: Comparison) -> ReportSpec:
        return ReportSpec("claims", (), (10_000,), plots=False, kind="summary", compare=compare)

    written = study_report._write_summary(study, spec(Comparison("RAD-SAC", "SAC", 10_000)))
    table = (tmp_path / "out" / "report/claims/comparisons.md").read_text()
    assert "| RAD-SAC | SAC | at 10k | EdgeFollow-v0 |" in table
    assert [str(p) for p in written][-1] == "report/claims/comparisons.md"
    with pytest.raises(StudyError, match="compare: no row of 'M2CURL-SAC'"):
        study_report._write_summary(study, spec(Comparison("M2CURL-SAC", "SAC", 10_000)))
    with pytest.raises(StudyError, match="no task where both have a final 50-episode evaluation"):
        study_report._write_summary(study, spec(Comparison("RAD-SAC", "SAC")))


def test_the_runs_table_lists_each_seed_with_its_final_score_and_share_at_the_goal(tmp_path) -> None:
    for seed, (s10, s20) in enumerate([(0.6, 0.9), (0.7, 0.95)]):
        run = make_run(tmp_path, f"sac_s{seed}", [0, 10_000, 20_000], [_ret(0.0), _ret(s10), _ret(s20)],
                       algo="sac", seed=seed, steps=20_000)  # fmt: skip
        (run / "eval_50_episodes.csv").write_text(
            "timesteps,episode,return,length,success\n"
            + "".join(f"20000,{i},{_ret(0.5)},200,{int(i < 10 * (seed + 1))}\n" for i in range(50))
        )
    make_run(tmp_path, "sac_s2", [0, 10_000], [_ret(0.0), _ret(0.4)], algo="sac", seed=2, steps=10_000)
    rows = summarise(load_runs([tmp_path]).runs, [10_000, 20_000])
    lines = runs_markdown(rows, [10_000, 20_000]).splitlines()
    assert lines[0] == "| task | method | seed | 10k | 20k | final (50 episodes) | at the goal | wall clock |"
    body = [line.split(" | ")[2:7] for line in lines[2:]]
    assert body == [["0", "0.60", "0.90", "0.50", "20 %"], ["1", "0.70", "0.95", "0.50", "40 %"],
                    ["2", "0.40", "—", "—", "—"]]  # fmt: skip
    csv_rows = runs_csv(rows, [10_000, 20_000]).splitlines()
    assert csv_rows[0] == "task,method,seed,run,10k,20k,final,final_success,wall_clock_min"
    assert csv_rows[1].split(",")[2:8] == ["0", "sac_s0", "0.6000", "0.9000", "0.5000", "0.2000"]


def test_the_runs_figure_has_a_panel_per_task_and_method_family_and_a_colour_per_variant(tmp_path) -> None:
    for seed in (0, 1):
        for variant in (None, "linear-lr"):
            extra = {} if variant is None else {"variant": variant}
            make_run(tmp_path, f"ppo_{variant}_s{seed}", [0, 10_000], [_ret(0.0), _ret(0.5)], algo="ppo", seed=seed,
                     steps=10_000, **extra)  # fmt: skip
        make_run(tmp_path, f"rad_s{seed}", [0, 10_000], [_ret(0.0), _ret(0.7)], algo="rad_ppo", seed=seed,
                 steps=10_000)  # fmt: skip
    make_run(tmp_path, "sfv_ppo", [0, 10_000], [0.0, 1.0], env=SFV, algo="ppo", steps=10_000)
    rows = summarise(load_runs([tmp_path]).runs, [10_000])
    layout = [(env, [(m.label, [r.method.variant for r in group]) for m, group in panels])
              for env, panels in run_panels(rows)]  # fmt: skip
    assert layout == [(EDGE, [("RAD-PPO", [None]), ("PPO", [None, "linear-lr"])]), (SFV, [("PPO", [None])])]
    png = plot_runs(rows, tmp_path / "runs.png")
    width, height = struct.unpack(">II", png.read_bytes()[16:24])  # the PNG header: 2 panels a row, 2 rows
    assert (width, height) == (920, 720)
    assert plot_runs(rows, tmp_path / "again.png").read_bytes() == png.read_bytes()
