"""m2r report: run folders as ``m2r finetune`` writes them -> table, sample efficiency, CSV, curves, errors."""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from m2r.cli import main
from m2r.report import (
    Method,
    ReportError,
    build_report,
    default_out_dir,
    fmt_steps,
    load_runs,
    method_label,
    to_csv,
    to_markdown,
    write_report,
)
from m2r.scores import reference_returns

HEADER = "timesteps,mean_return,std_return,mean_length,success_rate\n"
EDGE = "m2r/EdgeFollow-v0"


def make_run(
    root: Path,
    name: str,
    timesteps: Sequence[int],
    returns: Sequence[float],
    *,
    env: str = EDGE,
    algo: str = "sac",
    mode: str | None = None,
    obs_mode: str = "visuotactile",
    seed: int = 0,
    steps: int = 500_000,
    lambdas: Sequence[float] = (1.0, 1.0, 1.0, 1.0),
    state: str | None = "done",
    status_timesteps: int | None = None,
    **extra,
) -> Path:
    """A run folder like ``m2r finetune`` writes: config.yaml, eval.csv, status.json (``state=None``: none)."""
    run = root / name
    run.mkdir(parents=True)
    mode = mode or ("joint" if algo.startswith("m2curl") else "scratch")
    config = dict(env=env, algo=algo, mode=mode, obs_mode=obs_mode, seed=seed, steps=steps, out=str(run),
                  **dict(zip(("lambda_vv", "lambda_tt", "lambda_vt", "lambda_tv"), lambdas)), **extra)  # fmt: skip
    (run / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=True))
    rows = "".join(f"{t},{r!r},1.5,200,0.0\n" for t, r in zip(timesteps, returns))
    (run / "eval.csv").write_text(HEADER + rows)
    if state is not None:
        done_at = status_timesteps if status_timesteps is not None else (timesteps[-1] if timesteps else 0)
        (run / "status.json").write_text(json.dumps({"state": state, "timesteps": done_at, "total_steps": steps}))
    return run


def steps_grid(last: int = 500_000, every: int = 50_000) -> list[int]:
    return list(range(0, last + 1, every))


def cell(markdown: str, method: str, section: int = 0) -> list[str]:
    """The cells of ``method``'s row in the ``section``-th table of the Markdown."""
    tables = [block for block in markdown.split("\n\n") if block.startswith("| task")]
    for line in tables[section].splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        if cells[1] == method:
            return cells
    raise AssertionError(f"no row {method!r} in table {section}:\n{tables[section]}")


def csv_rows(report) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(to_csv(report))))


def test_mean_std_at_milestones_match_a_hand_computation(tmp_path) -> None:
    grid = steps_grid()  # 0, 50k, ..., 500k
    # value(t) = a + b * t / 1e5 per seed: at 100k -> a + b, at 500k -> a + 5b
    for seed, (a, b) in enumerate([(-50.0, 4.0), (-52.0, 5.0), (-48.0, 3.0)]):
        make_run(tmp_path, f"m2curl_s{seed}", grid, [a + b * t / 1e5 for t in grid], algo="m2curl_sac", seed=seed)
    # SAC evaluates every 40k: at 100k the value is the evaluation at 80k (the largest <= 100k)
    sac_grid = list(range(0, 520_001, 40_000))
    for seed, a in enumerate([-60.0, -64.0]):
        make_run(tmp_path, f"sac_s{seed}", sac_grid, [a + t / 1e5 for t in sac_grid], seed=seed)
    loaded = load_runs([tmp_path])
    report = build_report(loaded.runs, (100_000, 500_000))
    m2 = next(m for m in report.tasks[0].methods if m.label == "M2CURL-SAC (joint)")
    at100 = [-46.0, -47.0, -45.0]
    assert m2.values[100_000].values == pytest.approx(at100)
    assert m2.values[100_000].mean == pytest.approx(-46.0)
    assert m2.values[100_000].std == pytest.approx(math.sqrt(2 / 3))  # ddof=0 over the 3 seeds
    assert m2.values[500_000].mean == pytest.approx(np.mean([-30.0, -27.0, -33.0]))
    assert m2.values[500_000].std == pytest.approx(np.std([-30.0, -27.0, -33.0]))
    md = to_markdown(report)
    zero, expert = reference_returns(EDGE)

    def score(mean: float, std: float) -> str:  # (R - R_zero) / (R_expert - R_zero), the std in the same units
        return f"{(mean - zero) / (expert - zero):.2f} ± {std / (expert - zero):.2f}"

    assert cell(md, "M2CURL-SAC (joint)")[2:] == [
        "3", "**-46.0 ± 0.8**", score(-46, math.sqrt(2 / 3)), "**-30.0 ± 2.4**", score(-30, np.std([-30, -27, -33]))
    ]  # fmt: skip
    # SAC: seeds at 80k -> -59.2 and -63.2 (mean -61.2, std 2.0); at 500k the 480k evaluation -> -55.2, -59.2
    assert cell(md, "SAC")[2:] == ["2", "-61.2 ± 2.0", score(-61.2, 2.0), "-57.2 ± 2.0", score(-57.2, 2.0)]
    rows = {(r["method"], r["milestone"]): r for r in csv_rows(report)}
    sac = rows[("SAC", "100000")]
    assert float(sac["mean_return"]) == pytest.approx(-61.2) and float(sac["std_return"]) == pytest.approx(2.0)
    assert float(sac["mean_score"]) == pytest.approx((-61.2 - zero) / (expert - zero))
    assert float(sac["std_score"]) == pytest.approx(2.0 / (expert - zero))
    assert (sac["seeds"], sac["at_timesteps"], sac["clipped"], sac["n_values"]) == ("0 1", "100000", "False", "2")
    assert rows[("M2CURL-SAC (joint)", "500000")]["lambda_vt"] == "1.0" and sac["lambda_vt"] == ""
    # --precision
    assert cell(to_markdown(report, precision=2), "SAC")[3] == "-61.20 ± 2.00"


def test_an_env_without_reference_returns_has_no_score(tmp_path) -> None:
    make_run(tmp_path, "foreign", [0, 100_000], [-10.0, -5.0], env="mypkg:Foreign-v0")
    report = build_report(load_runs([tmp_path]).runs, (100_000,))
    assert report.tasks[0].reference_returns is None
    assert cell(to_markdown(report), "SAC")[2:] == ["1", "-5.0 ± 0.0", "–"]
    assert csv_rows(report)[0]["mean_score"] == ""


def test_sample_efficiency_reached_and_not_reached(tmp_path) -> None:
    grid = steps_grid(500_000, 20_000)
    # reference: -100 + 0.2 * t/1000 up to 100k (-> -80 at 100k), then flat at -80 ... -70 at 500k
    ref = [-100 + 0.2 * t / 1000 if t <= 100_000 else -80 + 10 * (t - 100_000) / 400_000 for t in grid]
    for seed in range(2):
        make_run(tmp_path, f"m2_s{seed}", grid, [r + (1 if seed else -1) for r in ref], algo="m2curl_sac", seed=seed)
    # RAD-SAC: the mean over its two seeds is -100 + 0.1 * t/1000: reaches -80 at 200k exactly, -70 at 300k
    for seed, off in enumerate([-3.0, 3.0]):
        make_run(tmp_path, f"rad_s{seed}", grid, [-100 + 0.1 * t / 1000 + off for t in grid], algo="rad_sac",
                 seed=seed)  # fmt: skip
    # SAC-state: the mean crosses -80 between evaluations: the first evaluation at or above it counts (140k)
    make_run(tmp_path, "state_s0", grid, [-100 + 0.15 * t / 1000 for t in grid], obs_mode="state")
    # SAC: never better than -90 -> not reached
    make_run(tmp_path, "sac_s0", grid, [-95 + 5 * t / 500_000 for t in grid])
    report = build_report(load_runs([tmp_path]).runs, (100_000, 500_000))
    task = report.tasks[0]
    assert [m.label for m in task.methods] == ["M2CURL-SAC (joint)", "RAD-SAC", "SAC", "SAC-state"]
    effs = {(m.label, ms): e for (meth, ms), e in task.efficiency.items() for m in task.methods if m.method == meth}
    assert ("M2CURL-SAC (joint)", 100_000) not in effs  # the reference is not compared with itself
    assert effs[("RAD-SAC", 100_000)].target == pytest.approx(-80.0)
    assert effs[("RAD-SAC", 100_000)].steps == 200_000  # after the milestone: twice the steps M2CURL needed
    assert effs[("RAD-SAC", 500_000)].steps == 300_000  # before the milestone: RAD beats M2CURL's 500k value early
    assert effs[("SAC-state", 100_000)].steps == 140_000  # -79 at 140k (-82 at 120k)
    assert effs[("SAC", 100_000)].steps is None and effs[("SAC", 100_000)].searched_to == 500_000
    md = to_markdown(report)
    assert cell(md, "M2CURL-SAC (joint)", 1)[2:] == ["(reference)", "target -80.0", "target -70.0"]
    assert cell(md, "RAD-SAC", 1)[2:] == ["M2CURL-SAC (joint)", "200k", "300k"]
    assert cell(md, "SAC", 1)[3:] == ["not reached (by 500k)", "not reached (by 500k)"]
    rows = {(r["method"], r["milestone"]): r for r in csv_rows(report)}
    assert (rows[("RAD-SAC", "100000")]["steps_to_reach"], rows[("RAD-SAC", "100000")]["reached"]) == ("200000", "True")
    assert (rows[("SAC", "500000")]["steps_to_reach"], rows[("SAC", "500000")]["reached"]) == ("", "False")
    assert rows[("M2CURL-SAC (joint)", "100000")]["role"] == "reference"
    assert float(rows[("SAC", "100000")]["reference_return"]) == pytest.approx(-80.0)


def test_references_per_family_and_override(tmp_path) -> None:
    grid = steps_grid()
    make_run(tmp_path, "m2sac", grid, [-50.0 + t / 1e4 for t in grid], algo="m2curl_sac")
    make_run(tmp_path, "m2sac_frozen", grid, [-60.0 + t / 1e4 for t in grid], algo="m2curl_sac", mode="frozen")
    make_run(tmp_path, "m2sac_intra", grid, [-70.0 + t / 1e4 for t in grid], algo="m2curl_sac",
             lambdas=(1, 1, 0, 0))  # fmt: skip
    make_run(tmp_path, "sac", grid, [-80.0 + t / 1e4 for t in grid])
    make_run(tmp_path, "m2ppo", grid, [-40.0 + t / 1e4 for t in grid], algo="m2curl_ppo")
    make_run(tmp_path, "ppo", grid, [-45.0 + t / 1e4 for t in grid], algo="ppo")
    runs = load_runs([tmp_path]).runs
    task = build_report(runs).tasks[0]
    refs = {m.label: (task.references[m.method].label if task.references[m.method] else None) for m in task.methods}
    assert refs == {
        "M2CURL-SAC (joint)": None,
        "M2CURL-SAC (frozen)": "M2CURL-SAC (joint)",
        "M2CURL-SAC (joint, intra-only)": "M2CURL-SAC (joint)",
        "SAC": "M2CURL-SAC (joint)",
        "M2CURL-PPO (joint)": None,
        "PPO": "M2CURL-PPO (joint)",
    }
    over = build_report(runs, reference="SAC").tasks[0]
    assert {m.label for m in over.methods if over.is_reference(m)} == {"SAC"}
    assert all(over.references[m.method].label == "SAC" for m in over.methods if m.label != "SAC")
    # M2CURL-PPO reaches SAC's 100k value (-70) at once: -40 at 0 steps
    ppo_eff = over.efficiency[(Method("m2curl_ppo", "joint", "visuotactile"), 100_000)]
    assert (ppo_eff.target, ppo_eff.steps) == (pytest.approx(-70.0), 0)
    with pytest.raises(ReportError, match=r"--reference 'RAD-SAC' matches no method; the methods are: .*SAC"):
        build_report(runs, reference="RAD-SAC")


def test_no_reference_in_a_family_is_a_note(tmp_path) -> None:
    grid = steps_grid()
    make_run(tmp_path, "sac", grid, [-50.0] * len(grid))
    make_run(tmp_path, "ppo", grid, [-50.0] * len(grid), algo="ppo")
    report = build_report(load_runs([tmp_path]).runs)
    md = to_markdown(report)
    assert cell(md, "SAC", 1)[2:] == ["—", "—", "—"]
    assert "no M2CURL-SAC run" in md and "no M2CURL-PPO run" in md


def test_milestone_clipped_to_what_every_seed_reached(tmp_path) -> None:
    # a short smoke-test run: seeds evaluated up to 2.4k and 5k of a 5k budget
    make_run(tmp_path, "s0", [0, 800, 1600, 2400], [-50.0, -40.0, -35.0, -31.5], steps=2400, seed=0)
    make_run(tmp_path, "s1", [0, 1000, 2000, 3000, 4000, 5000], [-52.0, -44.0, -36.0, -30.0, -20.0, -10.0],
             steps=5000, seed=1)  # fmt: skip
    # a finished run whose last evaluation (96k) falls short of the milestone by its eval frequency: not clipped
    make_run(tmp_path, "ppo", [0, 48_000, 96_000], [-9.0, -8.0, -7.0], algo="ppo", status_timesteps=100_000)
    report = build_report(load_runs([tmp_path]).runs, (2000, 100_000))
    sac = next(m for m in report.tasks[0].methods if m.label == "SAC")
    v = sac.values[100_000]
    assert (v.at, v.clipped, v.provisional) == (2400, True, False)  # both done: the clip is final
    assert v.values == pytest.approx([-31.5, -36.0])  # seed 1 read at 2.4k -> its 2k evaluation
    assert (sac.values[2000].at, sac.values[2000].clipped) == (2000, False)
    ppo = next(m for m in report.tasks[0].methods if m.label == "PPO")
    assert (ppo.values[100_000].at, ppo.values[100_000].clipped, ppo.values[100_000].mean) == (100_000, False, -7.0)
    md = to_markdown(report)
    assert cell(md, "SAC")[3::2] == ["-35.5 ± 0.5", "-33.8 ± 2.2 (at 2.4k)"]  # at 2k: -35 (1.6k), -36 (2k)
    assert cell(md, "PPO")[5] == "**-7.0 ± 0.0**"  # the best unclipped value
    assert "(at X): some seed has not trained up to the milestone" in md
    row = next(r for r in csv_rows(report) if r["method"] == "SAC" and r["milestone"] == "100000")
    assert (row["at_timesteps"], row["clipped"]) == ("2400", "True")


def test_runs_in_progress_are_marked(tmp_path) -> None:
    grid = steps_grid()
    make_run(tmp_path, "m2_s0", grid, [-30.0] * len(grid), algo="m2curl_sac", seed=0)
    make_run(tmp_path, "m2_s1", grid[:3], [-32.0] * 3, algo="m2curl_sac", seed=1, state="running")  # up to 100k
    make_run(tmp_path, "m2_s2", grid[:2], [-34.0] * 2, algo="m2curl_sac", seed=2, state=None)  # no status.json
    make_run(tmp_path, "sac_s0", grid, [-40.0 + t / 5e3 for t in grid])  # done: reaches -30 at 500k
    make_run(tmp_path, "sac_s1", grid[:4], [-60.0] * 4, seed=1, state="running")  # not yet
    # a run that has just started: a header-only eval.csv
    started = make_run(tmp_path, "sac_s2", [], [], seed=2, state="running", status_timesteps=700)
    # in progress but past the milestone: its value at 100k is final
    make_run(tmp_path, "ppo", grid[:4], [-5.0] * 4, algo="ppo", state="running")
    loaded = load_runs([tmp_path])
    assert loaded.skipped == [started.resolve()]
    report = build_report(loaded.runs, (100_000, 500_000), skipped=loaded.skipped)
    md = to_markdown(report)
    m2 = cell(md, "M2CURL-SAC (joint)")
    assert m2[2] == "3 (2)"
    assert m2[3] == "-32.0 ± 1.6 (at 50k) *"  # seed 2 has evaluated up to 50k only
    assert m2[5] == "-32.0 ± 1.6 (at 50k) *"
    ppo = cell(md, "PPO")
    assert (ppo[2], ppo[3], ppo[5]) == ("1 (1)", "**-5.0 ± 0.0**", "-5.0 ± 0.0 (at 150k) *")
    # SAC's mean curve covers up to 150k (seed 1): not reached there, and it may still reach the target
    assert cell(md, "SAC", 1)[3] == "not reached (by 150k) *"
    assert cell(md, "M2CURL-SAC (joint)", 1)[3] == "target -32.0 (at 50k) *"
    assert '*: runs still in progress (status.json missing or not "done")' in md
    assert "1 run(s) in progress with no evaluation yet were left out" in md and str(started.resolve()) in md
    row = next(r for r in csv_rows(report) if r["method"] == "M2CURL-SAC (joint)" and r["milestone"] == "500000")
    assert (row["runs"], row["in_progress"], row["provisional"]) == ("3", "2", "True")


def test_a_row_being_appended_to_eval_csv_of_a_running_run_is_ignored(tmp_path) -> None:
    run = make_run(tmp_path, "r", [0, 1000], [-5.0, -4.0], state="running")
    with open(run / "eval.csv", "a") as fh:
        fh.write("2000,-")  # torn last line, no newline yet
    (r,) = load_runs([tmp_path]).runs
    assert r.timesteps.tolist() == [0, 1000]
    (run / "status.json").write_text(json.dumps({"state": "done", "timesteps": 2000, "total_steps": 2000}))
    with pytest.raises(ReportError, match=r"eval.csv line 4: expected numbers .* got '2000,-'"):  # done: complete
        load_runs([tmp_path])


def test_discovery_recurses_dedups_and_skips_other_outputs(tmp_path) -> None:
    make_run(tmp_path / "finetune" / "edge", "sac_s0", [0, 10], [-1.0, 0.0], seed=0)
    make_run(tmp_path / "finetune" / "edge", "sac_s1", [0, 10], [-2.0, 0.0], seed=1)
    make_run(tmp_path / "finetune" / "push", "sac_s0", [0, 10], [-3.0, 0.0], env="m2r/ObjectPush-v0")
    pretrain = tmp_path / "pretrain" / "edge"  # m2r pretrain saves a config.yaml too
    pretrain.mkdir(parents=True)
    (pretrain / "config.yaml").write_text("data: x.h5\nepochs: 3\n")
    loaded = load_runs([tmp_path, tmp_path / "finetune" / "edge" / "sac_s0"])  # the same run twice
    assert len(loaded.runs) == 3
    report = build_report(loaded.runs)
    assert [t.env for t in report.tasks] == ["m2r/EdgeFollow-v0", "m2r/ObjectPush-v0"]
    assert default_out_dir(loaded.runs) == (tmp_path / "finetune" / "report").resolve()
    assert default_out_dir(loaded.runs[:1]) == (tmp_path / "finetune" / "edge" / "report").resolve()
    with pytest.raises(ReportError, match="not an m2r finetune run folder"):
        load_runs([pretrain])


def test_seeds_that_differ_in_config_get_a_note(tmp_path) -> None:
    make_run(tmp_path, "s0", [0, 10], [-1.0, 0.0], seed=0, learning_rate=3e-4)
    make_run(tmp_path, "s1", [0, 10], [-1.0, 0.0], seed=1, learning_rate=1e-3)
    md = to_markdown(build_report(load_runs([tmp_path]).runs))
    assert "SAC on m2r/EdgeFollow-v0: its seeds differ in config (learning_rate = 0.0003, 0.001)" in md


def test_method_labels() -> None:
    def label(algo: str, mode: str = "scratch", obs: str = "visuotactile", lambdas=None, variant=None) -> str:
        return method_label(Method(algo, mode, obs, lambdas, variant))

    assert label("m2curl_sac", "joint") == "M2CURL-SAC (joint)"
    assert label("m2curl_ppo", "frozen") == "M2CURL-PPO (frozen)"
    assert label("sac") == "SAC"
    assert label("rad_ppo") == "RAD-PPO"
    assert label("sac", obs="state") == "SAC-state"
    assert label("ppo", obs="visual") == "PPO [visual]"
    assert label("sac", obs="tactile") == "SAC [tactile]"
    assert label("sac", "frozen", "visuotactile_and_feature") == "SAC (frozen) [+feature]"
    assert label("ppo", obs="tactile_and_feature") == "PPO [tactile+feature]"
    assert label("sac", "frozen") == "SAC (frozen)"
    assert label("m2curl_sac", "joint", lambdas=(1, 1, 0, 0)) == "M2CURL-SAC (joint, intra-only)"
    assert label("m2curl_sac", "joint", lambdas=(0, 0, 1, 1)) == "M2CURL-SAC (joint, inter-only)"
    assert label("m2curl_sac", "joint", lambdas=(1, 0.5, 1, 1)) == "M2CURL-SAC (joint, λ=(1,0.5,1,1))"
    assert label("m2curl_sac", "joint", lambdas=(2, 2, 0, 0)) == "M2CURL-SAC (joint, intra-only λ=(2,2,0,0))"
    assert label("m2curl_sac", "joint", lambdas=(1, 1, 0, 0), variant="batch 64, intra-only") == (
        "M2CURL-SAC (joint, batch 64, intra-only)"  # the variant says it: not twice
    )
    assert label("m2curl_sac", "joint", lambdas=(0, 0, 1, 1), variant="batch 64") == (
        "M2CURL-SAC (joint, inter-only, batch 64)"
    )
    assert label("m2curl_sac", "finetune", "tactile") == "M2CURL-SAC (finetune) [tactile]"
    assert [fmt_steps(s) for s in (0, 950, 2400, 100_000, 123_456, 1_000_000, 1_250_000)] == [
        "0", "950", "2.4k", "100k", "123k", "1M", "1.25M"
    ]  # fmt: skip


def test_ablations_and_all_ones_lambdas_group_correctly(tmp_path) -> None:
    make_run(tmp_path, "a0", [0, 10], [-1.0, 0.0], algo="m2curl_sac", seed=0, lambdas=(1, 1, 1, 1))
    make_run(tmp_path, "a1", [0, 10], [-1.0, 0.0], algo="m2curl_sac", seed=1, lambdas=(1.0, 1.0, 1.0, 1.0))
    make_run(tmp_path, "b0", [0, 10], [-1.0, 0.0], algo="m2curl_sac", seed=0, lambdas=(1, 1, 0, 0))
    # λ of a baseline without the contrastive loss does not make a separate method
    make_run(tmp_path, "c0", [0, 10], [-1.0, 0.0], seed=0, lambdas=(1, 1, 0, 0))
    make_run(tmp_path, "c1", [0, 10], [-1.0, 0.0], seed=1)
    task = build_report(load_runs([tmp_path]).runs).tasks[0]
    assert [(m.label, len(m.runs)) for m in task.methods] == [
        ("M2CURL-SAC (joint)", 2), ("M2CURL-SAC (joint, intra-only)", 1), ("SAC", 2)
    ]  # fmt: skip


def test_variants_are_separate_methods_with_their_text_in_the_label(tmp_path) -> None:
    for seed in (0, 1):
        make_run(tmp_path, f"full{seed}", [0, 10], [-30.0, -20.0], mode="frozen", seed=seed)
        make_run(tmp_path, f"rand{seed}", [0, 10], [-30.0, -25.0], mode="frozen", seed=seed, variant="random-data")
    task = build_report(load_runs([tmp_path]).runs).tasks[0]
    assert [(m.label, len(m.runs)) for m in task.methods] == [
        ("SAC (frozen)", 2), ("SAC (frozen, random-data)", 2)
    ]  # fmt: skip
    make_run(tmp_path / "bad", "r", [0, 10], [-1.0, 0.0], variant=" ")
    with pytest.raises(ReportError, match="variant must be a non-empty string"):
        load_runs([tmp_path / "bad"])


def test_finetune_names_the_run_folder_after_its_variant_and_lambdas_and_rejects_an_empty_variant() -> None:
    from m2r.errors import InputError
    from m2r.rl.checks import check_numbers
    from m2r.run_folder import default_run_dir

    cfg = dict(env=EDGE, algo="sac", mode="frozen", obs_mode="visuotactile", seed=2, runs_dir="runs")
    assert default_run_dir(cfg).name == "m2r-EdgeFollow-v0__sac__frozen__visuotactile__s2"
    assert default_run_dir(cfg | {"variant": "random data / 2k"}).name == (
        "m2r-EdgeFollow-v0__sac__frozen__visuotactile__random-data-2k__s2"
    )
    with pytest.raises(InputError, match="--variant: expected a short non-empty text"):
        check_numbers(cfg | {"variant": ""})
    # M2CURL's non-uniform λ name the folder, so an ablation does not collide with the full method's run
    joint = cfg | {"algo": "m2curl_sac", "mode": "joint", "lambda_vt": 0.0, "lambda_tv": 0.0}
    assert default_run_dir(joint).name == "m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__intra-only__s2"
    assert default_run_dir(joint | {"variant": "batch 64, intra-only"}).name == (
        "m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__batch-64-intra-only__s2"
    )  # the variant says it already
    assert default_run_dir(joint | {"lambda_vt": 1.0, "lambda_tv": 0.5, "variant": "b64"}).name == (
        "m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__lambda-1-1-1-0.5__b64__s2"
    )
    assert default_run_dir(joint | {"lambda_vt": 1.0, "lambda_tv": 1.0}).name == (
        "m2r-EdgeFollow-v0__m2curl_sac__joint__visuotactile__s2"
    )  # the paper's weights: no λ part
    assert default_run_dir(cfg | {"lambda_vt": 0.0}).name == "m2r-EdgeFollow-v0__sac__frozen__visuotactile__s2"


def _bad(tmp_path: Path, what: str) -> Path:
    """A folder of runs with one defect ``what``; returns the path to give m2r report."""
    good = make_run(tmp_path, "good", [0, 10], [-1.0, 0.0], seed=0)
    if what == "duplicate seed":
        make_run(tmp_path / "copy", "good", [0, 10], [-1.0, 0.0], seed=0)
        return tmp_path
    run = make_run(tmp_path, "bad", [0, 10], [-1.0, 0.0], seed=1)
    if what == "eval missing":
        (run / "eval.csv").unlink()
    elif what == "eval empty":
        (run / "eval.csv").write_text("")
    elif what == "eval header only":
        (run / "eval.csv").write_text(HEADER)
    elif what == "eval wrong header":
        (run / "eval.csv").write_text("step,reward\n0,1\n")
    elif what == "eval not numbers":
        (run / "eval.csv").write_text(HEADER + "0,-1,0,1,0\n10,abc,0,1,0\n")
    elif what == "eval not increasing":
        (run / "eval.csv").write_text(HEADER + "0,-1,0,1,0\n10,-1,0,1,0\n10,-1,0,1,0\n")
    elif what == "config missing keys":
        (run / "config.yaml").write_text(yaml.safe_dump({"env": EDGE, "algo": "sac", "seed": 1}))
    elif what == "config missing lambdas":
        (run / "config.yaml").write_text(yaml.safe_dump(
            {"env": EDGE, "algo": "m2curl_sac", "mode": "joint", "obs_mode": "visuotactile", "seed": 1}))  # fmt: skip
    elif what == "config bad algo":
        (run / "config.yaml").write_text((run / "config.yaml").read_text().replace("algo: sac", "algo: td3"))
    elif what == "config not yaml":
        (run / "config.yaml").write_text("env: [unclosed\n")
    elif what == "config not mapping":
        (run / "config.yaml").write_text("- 1\n- 2\n")
    elif what == "status not json":
        (run / "status.json").write_text("{state: done")
    else:
        raise AssertionError(what)
    assert good.exists()
    return tmp_path


ERRORS = {
    "duplicate seed": r"duplicate seed: .*good and .*good are both SAC on m2r/EdgeFollow-v0 with seed 0",
    "eval missing": r"bad/eval.csv is missing: expected a header `timesteps,mean_return,std_return,mean_length",
    "eval empty": r"bad/eval.csv is empty: expected a header `timesteps,mean_return",
    "eval header only": r"bad/eval.csv has no evaluation rows",
    "eval wrong header": r"bad/eval.csv has header 'step,reward', missing column\(s\) timesteps, mean_return",
    "eval not numbers": r"bad/eval.csv line 3: expected numbers for timesteps and mean_return, got '10,abc,0,1,0'",
    "eval not increasing": r"bad/eval.csv line 4: timesteps 10 after 10: timesteps must increase",
    "config missing keys": r"bad/config.yaml is missing required key\(s\) mode, obs_mode",
    "config missing lambdas": r"bad/config.yaml is missing required key\(s\) lambda_vv, lambda_tt, lambda_vt, lam",
    "config bad algo": r"bad/config.yaml: algo='td3' is not one of m2curl_sac, rad_sac, sac",
    "config not yaml": r"bad/config.yaml is not valid YAML",
    "config not mapping": r"bad/config.yaml must be a YAML mapping, got list",
    "status not json": r"bad/status.json is not valid JSON",
}


@pytest.mark.parametrize("what", list(ERRORS))
def test_clear_errors(tmp_path, what) -> None:
    path = _bad(tmp_path, what)
    with pytest.raises(ReportError, match=ERRORS[what]):
        load_runs([path])


def test_no_run_folders_names_the_paths(tmp_path) -> None:
    (tmp_path / "empty").mkdir()
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("x")
    with pytest.raises(ReportError, match=r"no run folders found under .*empty, .*other \(a run folder holds"):
        load_runs([tmp_path / "empty", tmp_path / "other"])
    with pytest.raises(ReportError, match=r"nope does not exist"):
        load_runs([tmp_path / "nope"])
    with pytest.raises(ReportError, match=r"has an evaluation yet"):
        make_run(tmp_path / "fresh", "r", [], [], state="running")
        load_runs([tmp_path / "fresh"])
    assert isinstance(ReportError("x"), ValueError)


def test_cli_prints_the_table_writes_files_and_a_real_curve_image(tmp_path, capsys) -> None:
    grid = steps_grid(200_000, 10_000)
    rng = np.random.default_rng(0)
    for algo, start in (("m2curl_sac", -80.0), ("sac", -100.0)):
        for seed in range(3):
            returns = [start + 60 * (1 - math.exp(-t / 50_000)) + rng.normal(0, 2) for t in grid]
            make_run(tmp_path / "runs", f"{algo}_s{seed}", grid, returns, algo=algo, seed=seed)
    out = tmp_path / "report"
    assert main(["report", str(tmp_path / "runs"), "--out", str(out), "--milestones", "50000", "200000"]) == 0
    printed = capsys.readouterr().out
    assert "| EdgeFollow-v0 | M2CURL-SAC (joint) | 3" in printed and "50k steps" in printed
    assert printed.rstrip().splitlines()[-4:] == [
        "wrote:", f"  {out / 'report.md'}", f"  {out / 'report.csv'}", f"  {out / 'curves_EdgeFollow-v0.png'}"
    ]  # fmt: skip
    md = (out / "report.md").read_text()
    assert "## Evaluation return" in md and "![EdgeFollow-v0](curves_EdgeFollow-v0.png)" in md
    assert len(list(csv.DictReader((out / "report.csv").open()))) == 4  # 2 methods x 2 milestones
    assert sorted(p.name for p in out.iterdir()) == ["curves_EdgeFollow-v0.png", "report.csv", "report.md"]  # no temps
    image = np.asarray(Image.open(out / "curves_EdgeFollow-v0.png").convert("RGB"))
    assert image.shape[0] > 200 and image.shape[1] > 300
    assert image.std() > 10  # not blank
    colors = {tuple(c) for c in image.reshape(-1, 3)[::7]}
    assert len(colors) > 50  # lines, bands, text: not a flat fill
    # the two curves are drawn in their own colours (tab10 blue and orange)
    flat = image.reshape(-1, 3).astype(int)
    for rgb in ((31, 119, 180), (255, 127, 14)):
        assert (np.abs(flat - rgb).sum(axis=1) < 30).sum() > 100, rgb


def test_cli_errors_exit_2(tmp_path, capsys) -> None:
    (tmp_path / "empty").mkdir()
    assert main(["report", str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("m2r report: error: no run folders found under") and "empty" in err
    assert main(["report"]) == 2
    assert "give run folders" in capsys.readouterr().err
    make_run(tmp_path / "runs", "r", [0, 10], [-1.0, 0.0])
    assert main(["report", str(tmp_path / "runs"), "--reference", "M2CURL-PPO (joint)", "--no-plots"]) == 2
    assert "matches no method" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["report", str(tmp_path / "runs"), "--milestones", "0"])


def test_write_report_without_plots_and_default_out(tmp_path) -> None:
    make_run(tmp_path / "runs", "a", [0, 10], [-1.0, 0.0], seed=0)
    make_run(tmp_path / "runs", "b", [0, 10], [-1.0, 0.0], seed=1)
    loaded = load_runs([tmp_path / "runs"])
    paths = write_report(build_report(loaded.runs), default_out_dir(loaded.runs), plots=False)
    assert [p.name for p in paths] == ["report.md", "report.csv"]
    assert all(p.parent == (tmp_path / "runs" / "report").resolve() for p in paths)


def test_mean_curve_over_different_evaluation_schedules(tmp_path) -> None:
    make_run(tmp_path, "a", [0, 10, 20, 30], [0.0, 1.0, 2.0, 3.0], seed=0)
    make_run(tmp_path, "b", [5, 15, 25], [10.0, 20.0, 30.0], seed=1)
    (sac,) = build_report(load_runs([tmp_path]).runs, (20,)).tasks[0].methods
    # the range both seeds cover is [5, 25]; each seed holds its last evaluation until its next one
    assert sac.curve.timesteps.tolist() == [5, 10, 15, 20, 25]
    assert sac.curve.mean.tolist() == pytest.approx([5.0, 5.5, 10.5, 11.0, 16.0])
    assert sac.curve.std.tolist() == pytest.approx([5.0, 4.5, 9.5, 9.0, 14.0])
    assert sac.values[20].values == [2.0, 20.0]


def test_default_reference_prefers_joint_then_finetune(tmp_path) -> None:
    grid = [0, 10]
    make_run(tmp_path, "frozen", grid, [-1.0, 0.0], algo="m2curl_sac", mode="frozen")
    make_run(tmp_path, "finetune", grid, [-1.0, 0.0], algo="m2curl_sac", mode="finetune")
    make_run(tmp_path, "visual", grid, [-1.0, 0.0], algo="m2curl_sac", obs_mode="visual")  # not the paper's setting
    make_run(tmp_path, "sac", grid, [-1.0, 0.0])
    task = build_report(load_runs([tmp_path]).runs).tasks[0]
    assert {m.label for m in task.methods if task.is_reference(m)} == {"M2CURL-SAC (finetune)"}


def test_default_reference_prefers_the_methods_own_variant(tmp_path) -> None:
    grid = [0, 10, 20]
    make_run(tmp_path, "m2curl", grid, [-3.0, -2.0, -1.0], algo="m2curl_sac", mode="joint")
    make_run(tmp_path, "m2curl_b64", grid, [-3.0, -2.5, -2.0], algo="m2curl_sac", mode="joint", variant="batch 64")
    make_run(tmp_path, "rad_b64", grid, [-3.0, -2.2, -2.0], algo="rad_sac", mode="scratch", variant="batch 64")
    make_run(tmp_path, "rad_other", grid, [-3.0, -2.0, -2.0], algo="rad_sac", mode="scratch", variant="other")
    make_run(tmp_path, "rad", grid, [-3.0, -2.0, -2.0], algo="rad_sac", mode="scratch")
    make_run(tmp_path, "m2curl_100k", grid, [-3.0, -2.0, -2.0], algo="m2curl_sac", mode="joint", variant="100k")
    task = build_report(load_runs([tmp_path]).runs, (20,)).tasks[0]
    refs = {m.label: (task.references[m.method].label if task.references[m.method] else None) for m in task.methods}
    assert refs == {
        "M2CURL-SAC (joint)": None,
        "M2CURL-SAC (joint, batch 64)": None,
        "RAD-SAC (batch 64)": "M2CURL-SAC (joint, batch 64)",
        "RAD-SAC (other)": "M2CURL-SAC (joint)",  # no M2CURL of its variant: the one without a variant
        "RAD-SAC": "M2CURL-SAC (joint)",
        "M2CURL-SAC (joint, 100k)": "M2CURL-SAC (joint)",  # the only one of its variant: the family's main one
    }
    chosen = {m.label for m in task.methods if task.is_reference(m)}
    assert chosen == {"M2CURL-SAC (joint)", "M2CURL-SAC (joint, batch 64)"}
    # RAD-SAC at batch 64 reaches M2CURL-SAC batch 64's -2.0 at 20 (it would never reach M2CURL-SAC's -1.0)
    rad_b64 = next(m for m in task.methods if m.label == "RAD-SAC (batch 64)")
    assert task.efficiency[(rad_b64.method, 20)].steps == 20


def test_episodes_lists_each_evaluation_and_the_lost_episodes(capsys) -> None:
    from m2r.report.episodes import main, summarise

    runs = Path(__file__).resolve().parents[1] / "studies" / "edge_follow" / "runs" / "ppo_100k"
    run = next(runs.glob("m2r-EdgeFollow-v0__m2curl_ppo__joint__visuotactile__100k__s2__100k-*"))
    lines, last = summarise(run)
    assert lines[0] == run.name and len(lines) == 1 + 11  # one line per evaluation, 0 to 100k
    assert "success 0/10" in lines[1] and "#0 " in lines[1]  # the untrained policy: every episode below 0.5
    assert "success 10/10  below 0.5: -" in lines[2] and last is not None
    assert main([str(run), "--file", "eval_50_episodes.csv"]) == 0
    printed = capsys.readouterr().out
    assert "success" in printed and printed.strip().endswith("± 0.00") and "1 runs, last evaluation: mean" in printed
