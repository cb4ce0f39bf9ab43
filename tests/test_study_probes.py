"""A study's probe grids: ``m2r probe`` jobs on the study's encoders (and random-init baselines), run for real,
the same as the command run by hand, rerun as a no-op, refused when their settings change, and reported as
tables whose numbers follow from the probe files."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from m2r.cli import main
from m2r.study import StudyError

REPO = Path(__file__).resolve().parents[1]

STUDY = {
    "name": "probed",
    "out": "probed",
    "threads": 1,
    "datasets": {
        "edge": {
            "config": "edge_follow_expert",
            "episodes": 4,
            "max_episode_steps": 30,
            "expert_noise": 0.3,
            "workers": 1,
        }
    },
    "encoders": {
        name: {
            "config": "default",
            "dataset": "edge",
            "max_steps": 6,
            "batch_size": 32,
            "val_batch_size": 16,
            "features_dim": 16,
            "proj_dim": 16,
            "hidden_dim": 32,
            "norm_frames": 64,
            "val_every": 6,
            "ckpt_every": 6,
            "val_fraction": 0.25,
            "seed": seed,
        }
        for name, seed in (("edge", 0), ("edge.seed1", 1))
    },
    "probes": {
        "trained": {"encoder": ["edge", "edge.seed1"]},
        "trained_random": {"encoder": ["edge", "edge.seed1"], "random_init": True, "init_seed": [0, 1]},
    },
    "report": [
        {"name": "probes", "kind": "probes", "grids": ["trained", "trained_random"]},
        {"name": "baselines_only", "kind": "probes", "grids": ["trained_random"]},
    ],
}


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), *filter(None, env.get("PYTHONPATH", "").split(os.pathsep))])
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def _write(folder: Path, study: dict) -> Path:
    file = folder / "probed.yaml"
    file.write_text(yaml.safe_dump(study, sort_keys=False))
    return file


def _load(file: Path):
    from m2r.cli.study import stage_parsers
    from m2r.study import load_study

    return load_study(file, stage_parsers())


@pytest.fixture(scope="module")
def probed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The study run with 2 workers; returns its file (its folder is ``probed/`` beside it)."""
    file = _write(tmp_path_factory.mktemp("probes"), STUDY)
    proc = subprocess.run([sys.executable, "-m", "m2r", "study", "run", str(file), "--workers", "2"],
                          env=_env(), capture_output=True, text=True, timeout=600)  # fmt: skip
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return file


def _result(study, job) -> dict:
    return json.loads((study.out / job.folder / "probe.json").read_text())


def test_probe_jobs_come_after_their_encoders_and_record_what_they_probed(probed) -> None:
    from m2r.study.runner import study_states

    study = _load(probed)
    assert [j.stage for j in study.jobs] == ["collect", "pretrain", "pretrain"] + ["probe"] * 6
    assert {s.state for s in study_states(study, study.out).values()} == {"done"}
    data, enc0, enc1 = (j.folder for j in study.jobs[:3])
    probes = study.jobs[3:]
    assert [Path(j.slot).name for j in probes] == ["edge", "edge.seed1", "edge.random0", "edge.random1",
                                                   "edge.seed1.random0", "edge.seed1.random1"]  # fmt: skip
    assert probes[0].deps == (enc0, data) and probes[5].deps == (enc1, data)
    for job in probes:
        result = _result(study, job)
        config = yaml.safe_load((study.out / job.folder / "config.yaml").read_text())
        assert config["data"] == data and config["encoder"] == result["encoder"]  # relative to the study folder
        assert result["env_id"] == "m2r/EdgeFollow-v0" and set(result["architecture"]) == {"visual", "tactile"}
        assert math.isfinite(result["mean_r2"])
    # each encoder is scored on its own pretraining split; the random encoders on the split of the one they copy
    assert [_result(study, j)["split"]["seed"] for j in probes] == [0, 1, 0, 0, 1, 1]
    trained = _result(study, probes[0])
    assert trained["pretraining"]["global_step"] == 6 and "val/loss_vt" in trained["pretraining"]["final"]
    assert _result(study, probes[2])["pretraining"] == {}  # a random encoder has no pretraining
    assert _result(study, probes[2])["mean_r2"] != _result(study, probes[3])["mean_r2"]  # init seeds differ


def test_a_study_probe_is_the_probe_command_run_by_hand(probed, tmp_path) -> None:
    study = _load(probed)
    job = study.jobs[4]  # edge.seed1, on its own split (seed 1)
    out = tmp_path / "by_hand.json"
    here = os.getcwd()
    os.chdir(study.out)
    try:
        assert main(["probe", "--encoder", job.options["encoder"], "--data", job.options["data"], "--threads", "1",
                     "--out", str(out)]) == 0  # fmt: skip
    finally:
        os.chdir(here)
    by_hand, in_study = json.loads(out.read_text()), _result(study, job)
    assert by_hand["r2"] == in_study["r2"] and by_hand["split"] == in_study["split"] == {"val_fraction": 0.25,
                                                                                         "seed": 1}  # fmt: skip


def test_the_probe_report_compares_each_encoder_with_the_random_encoders_of_its_split(probed, capsys) -> None:
    from m2r.study.report import write_study_report

    study = _load(probed)
    notes: list[str] = []
    written = write_study_report(study, note=notes.append)
    assert sorted(p.name for p in written) == ["probes.csv", "probes.md", "probes.png"]
    assert len(notes) == 1 and "baselines_only" in notes[0] and "left out" in notes[0]  # no encoder of its own
    results = {Path(j.slot).name: _result(study, j) for j in study.jobs if j.stage == "probe"}
    table = (study.out / "report" / "probes" / "probes.md").read_text()
    diffs = []
    for name, randoms in (("edge", ("edge.random0", "edge.random1")),
                          ("edge.seed1", ("edge.seed1.random0", "edge.seed1.random1"))):  # fmt: skip
        mean = sum(results[r]["mean_r2"] for r in randoms) / 2
        diffs.append(results[name]["mean_r2"] - mean)
        row = next(line for line in table.splitlines() if f"| {name} |" in line)
        assert f"| {results[name]['mean_r2']:.3f} |" in row and f"| {diffs[-1]:+.3f} |" in row
        assert ", 2 |" in row  # two random encoders on its split, not four
    wins = sum(results[n]["mean_r2"] > max(results[f"{n}.random{i}"]["mean_r2"] for i in (0, 1))
               for n in ("edge", "edge.seed1"))  # fmt: skip
    assert f"| trained | EdgeFollow | {diffs[0]:+.3f}, {diffs[1]:+.3f} | " in table and f"| {wins} / 2 |" in table
    csv_rows = (study.out / "report" / "probes" / "probes.csv").read_text().splitlines()
    assert csv_rows[0].startswith("grid,task,encoder,field,scored")
    assert any(r.startswith("trained,m2r/EdgeFollow-v0,edge,mean,") for r in csv_rows)
    before = {p.name: p.read_bytes() for p in (study.out / "report" / "probes").glob("*.[mc]*")}
    write_study_report(study, note=lambda _: None)
    assert {p.name: p.read_bytes() for p in (study.out / "report" / "probes").glob("*.[mc]*")} == before


def test_a_probed_study_reruns_as_a_no_op_and_refuses_a_changed_probe(probed, tmp_path, capsys) -> None:
    study = _load(probed)
    mtimes = {p: p.stat().st_mtime_ns for p in study.out.glob("probes/**/probe.json")}
    assert main(["study", "run", str(probed), "--workers", "1"]) == 0
    assert "nothing to do" in capsys.readouterr().out
    assert {p: p.stat().st_mtime_ns for p in study.out.glob("probes/**/probe.json")} == mtimes
    # the same probe slot with another ridge strength: the folder holds another job's settings
    changed = json.loads(json.dumps(STUDY))
    changed["probes"]["trained"]["alphas"] = [1.0]
    file = probed.parent / "changed.yaml"
    file.write_text(yaml.safe_dump(changed, sort_keys=False))
    capsys.readouterr()
    assert main(["study", "run", str(file), "--only", "trained", "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert "holds another job's settings" in err and "alphas" in err
    assert {p: p.stat().st_mtime_ns for p in study.out.glob("probes/**/probe.json")} == mtimes


@pytest.mark.parametrize(
    "probes, match",
    [
        ({"p": {"encoder": "nope"}}, r"probes 'p'.*encoder 'nope' is not one of the study's encoders"),
        ({"p": {"encoder": "edge", "dataset": "other"}}, r"dataset 'other' is not one of the study's datasets"),
        ({"p": {"encoder": "edge", "data": "x.h5"}}, r"data is set by the study"),
        ({"p": {"random_init": True}}, r"probes 'p': needs encoder"),
        ({"p": {"encoder": "edge", "init_seed": []}}, r"init_seed: an empty list makes no probes"),
        ({"p": {"encoder": "edge", "alpha": [1.0]}}, r"unknown m2r probe option 'alpha' \(did you mean alphas"),
    ],
)
def test_a_bad_probe_grid_is_one_error_naming_it(tmp_path, probes, match) -> None:
    study = {**STUDY, "probes": probes, "report": None}
    with pytest.raises(StudyError, match=match):
        _load(_write(tmp_path, study))


def test_a_probe_two_grids_name_runs_once(tmp_path) -> None:
    from m2r.study.runner import select_jobs

    probes = {**STUDY["probes"], "shared": {"encoder": ["edge"], "random_init": True, "init_seed": [1, 2]}}
    study = _load(_write(tmp_path, {**STUDY, "probes": probes}))
    shared = [j for j in study.jobs if "shared" in j.groups]
    assert [Path(j.slot).name for j in shared] == ["edge.random1", "edge.random2"]
    assert shared[0].groups == ("trained_random", "shared") and shared[1].groups == ("shared",)
    assert len([j for j in study.jobs if j.stage == "probe"]) == 7  # 6, and edge.random2
    chosen = select_jobs(study, ["shared"])
    assert [j.slot for j in chosen.jobs if j.stage == "probe"] == [j.slot for j in shared]


def test_a_probes_report_names_probe_grids(tmp_path) -> None:
    study = {**STUDY, "report": {"kind": "probes", "grids": ["nope"]}}
    with pytest.raises(StudyError, match=r"grids: \['nope'\] not among the study's probe grids \(trained, "):
        _load(_write(tmp_path, study))


def _probe(grid: str, encoder: str, mean: float, split: int, random_init: bool = False, r2: dict | None = None,
           **extra):  # fmt: skip
    from m2r.report.probes import Probe

    result = {"data": "d", "split": {"val_fraction": 0.1, "seed": split}, "architecture": {"visual": "nature"},
              "env_id": "m2r/ObjectPush-v0", "random_init": random_init, "mean_r2": mean, "mean_r2_all": mean - 0.1,
              "r2": r2 or {}, "unscored": {"z": "held"}, **extra}  # fmt: skip
    return Probe(grid, encoder, result)


def test_a_stacked_probe_is_compared_with_random_encoders_of_the_same_stack_only() -> None:
    from m2r.report.probes import probe_rows

    probes = [_probe("g", "a", 0.9, 0), _probe("g", "a, 3-step feature stack", 0.95, 0, feature_stack=3),
              _probe("r", "a", 0.8, 0, True), _probe("r", "a", 0.7, 0, True, feature_stack=3),
              _probe("r", "a", 0.6, 0, True, feature_stack=1)]  # fmt: skip
    one, three = probe_rows(probes)
    assert [p.mean_r2 for p in one.randoms] == [0.8, 0.6]  # no feature_stack in probe.json: one frame
    assert [p.mean_r2 for p in three.randoms] == [0.7]


def test_a_probe_with_a_feature_stack_fits_the_features_of_the_last_frames(probed, tmp_path) -> None:
    study = _load(probed)
    job = study.jobs[3]  # edge, on its own split
    here = os.getcwd()
    os.chdir(study.out)
    try:
        for k in (1, 3):
            assert main(["probe", "--encoder", job.options["encoder"], "--data", job.options["data"], "--threads", "1",
                         "--feature-stack", str(k), "--out", str(tmp_path / f"stack{k}.json")]) == 0  # fmt: skip
    finally:
        os.chdir(here)
    one, three = (json.loads((tmp_path / f"stack{k}.json").read_text()) for k in (1, 3))
    assert (one["feature_stack"], three["feature_stack"]) == (1, 3)
    assert three["features_dim"] == 3 * one["features_dim"] and three["n_test_frames"] == one["n_test_frames"]
    assert one["r2"] == _result(study, job)["r2"]  # one frame: the study's probe of the same encoder


def test_probe_rows_pair_each_encoder_with_the_random_encoders_of_its_split_only() -> None:
    from m2r.report.probes import probe_groups, probe_rows, probes_markdown

    probes = [
        _probe("g", "a", 0.90, 0, r2={"x": 0.9, "y": 0.5, "z": 0.99}),
        _probe("g", "b", 0.70, 1),
        _probe("r", "a", 0.80, 0, True, r2={"x": 0.95, "y": 0.4, "z": 0.0}),
        _probe("r", "a", 0.86, 0, True, r2={"x": 0.80, "y": 0.3, "z": 0.0}),
        _probe("r", "b", 0.75, 1, True),
    ]
    a, b = probe_rows(probes)
    assert [p.encoder for p in a.randoms] == ["a", "a"] and len(b.randoms) == 1
    assert a.above_random == pytest.approx(0.90 - 0.83) and a.beats_every_random
    assert b.above_random == pytest.approx(-0.05) and not b.beats_every_random
    assert a.scored_fields_above() == (1, 2)  # y beats the best random (0.4); x does not; z is not scored
    (group,) = probe_groups([a, b])
    assert len(group.compared) == 2
    table = probes_markdown([a, b])
    assert "| g | ObjectPush | +0.070, -0.050 | +0.010 ± 0.085 | 1 / 2 | +0.010 ± 0.085 |" in table


def test_probes_without_random_encoders_are_reported_without_random_columns() -> None:
    from m2r.report.probes import probe_rows, probes_markdown

    final = {"val/loss_vv": 1.0, "val/loss_tt": 2.0, "val/loss_vt": 3.0, "val/loss_tv": 4.0,
             "val/retrieval_v2t": 0.25, "val/retrieval_t2v": 0.5}  # fmt: skip
    probes = [_probe("p", "a", 0.90, 0, r2={"x": 0.9, "z": 0.99}, pretraining={"global_step": 200, "final": final}),
              _probe("p", "b", 0.75, 0, r2={"x": 0.7, "z": 0.5})]  # fmt: skip
    table = probes_markdown(probe_rows(probes))
    assert "random" not in table
    assert "| p | ObjectPush | a | 200 | 1.00, 2.00, 3.00, 4.00 | 0.250 / 0.500 | 0.900 | 0.800 |" in table
    assert "| p | ObjectPush | b | – | – | – | 0.750 | 0.650 |" in table
    assert "| x | – | 0.900 | 0.700 |" in table and "| z (not in the mean) | – | 0.990 | 0.500 |" in table


def test_a_probe_grid_scores_on_a_test_dataset_it_names(tmp_path) -> None:
    datasets = {**STUDY["datasets"], "other": {**STUDY["datasets"]["edge"], "seed": 7}}
    probes = {"moved": {"encoder": "edge", "test_dataset": ["other", "edge"]}}
    study = _load(_write(tmp_path, {**STUDY, "datasets": datasets, "probes": probes, "report": None}))
    edge, other = (j.folder for j in study.jobs[:2])
    on_other, on_edge = (j for j in study.jobs if j.stage == "probe")
    assert [Path(j.slot).name for j in (on_other, on_edge)] == ["edge__on_other", "edge__on_edge"]
    assert on_other.options["data"] == edge and on_other.options["test_data"] == other
    assert other in on_other.deps and on_edge.deps == (study.jobs[2].folder, edge)
    bad = {"moved": {"encoder": "edge", "test_dataset": "nope"}}
    with pytest.raises(StudyError, match=r"probes 'moved'.*test_dataset 'nope' is not one of the study's datasets"):
        _load(_write(tmp_path, {**STUDY, "probes": bad, "report": None}))


def test_a_probe_with_test_data_is_the_same_fit_scored_on_every_episode_of_it(probed, tmp_path, capsys) -> None:
    import h5py

    study = _load(probed)
    job = study.jobs[3]  # edge, on its own split
    encoder, data = (str(study.out / job.options[k]) for k in ("encoder", "data"))
    other = tmp_path / "other.h5"
    assert main(["collect", "--config", "edge_follow_expert", "--episodes", "2", "--max-episode-steps", "12",
                 "--seed", "9", "--workers", "1", "--no-progress", "--out", str(other)]) == 0  # fmt: skip
    moved = tmp_path / "moved.json"
    assert main(["probe", "--encoder", encoder, "--data", data, "--test-data", str(other), "--threads", "1",
                 "--out", str(moved)]) == 0  # fmt: skip
    result, plain = json.loads(moved.read_text()), _result(study, job)
    assert result["test_data"] == str(other) and plain["test_data"] is None
    # the same probe (training frames, ridge strength picked on the same selection episodes), other frames scored
    for key in ("alpha", "alpha_selection", "n_train_frames", "split"):
        assert result[key] == plain[key], key
    with h5py.File(other) as f:
        assert result["n_test_frames"] == sum(len(f[e]["observations"]["state"]) for e in f) == 26
    push = tmp_path / "push.h5"
    assert main(["collect", "--env", "m2r/ObjectPush-v0", "--policy", "random", "--episodes", "1", "--workers", "1",
                 "--max-episode-steps", "3", "--no-progress", "--out", str(push)]) == 0  # fmt: skip
    capsys.readouterr()
    assert main(["probe", "--encoder", encoder, "--data", data, "--test-data", str(push), "--threads", "1"]) == 2
    err = capsys.readouterr().err
    assert "--test-data" in err and "push.h5 has env m2r/ObjectPush-v0" in err and "m2r/EdgeFollow-v0" in err


def test_probes_scored_on_different_frames_are_also_compared_by_their_error() -> None:
    from m2r.report.probes import probe_rows, probes_markdown

    r2 = {"x": 0.75, "y": -3.0, "z": 0.5, "fixed": math.nan}
    same = [_probe("p", "a", 0.5, 0, r2=r2, std={"x": 0.2, "y": 0.1, "z": 1.0}),
            _probe("p", "b", 0.5, 0, r2=r2, std={"x": 0.2, "y": 0.1, "z": 1.0})]  # fmt: skip
    table = probes_markdown(probe_rows(same))
    assert "probe error" not in table and "| x | 0.2 | 0.750 | 0.750 |" in table
    own_split = [same[0], _probe("p", "b", 0.5, 1, r2=r2, std={"x": 0.4, "y": 0.05, "z": 1.0})]
    assert "probe error" not in probes_markdown(probe_rows(own_split))  # held-out episodes of its own data
    moved = [same[0], _probe("p", "b", 0.5, 0, r2=r2, std={"x": 0.4, "y": 0.05, "z": 1.0}, test_data="d2")]
    table = probes_markdown(probe_rows(moved))
    assert "| x | – | 0.750 | 0.750 |" in table  # no one held-out std for both
    # std × √(1 − R²): 0.2 × 0.5, 0.4 × 0.5; 0.1 × 2, 0.05 × 2; z is not in the mean and not listed
    assert "| x | 0.1 | 0.2 |" in table and "| y | 0.2 | 0.1 |" in table and "| z |" not in table
    assert "| fixed | – | – | – |" in table and "| fixed |" not in table.split("probe error")[1]  # no error of it
