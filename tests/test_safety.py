"""Nothing is silently replaced or misread: an existing run or a file that is not a dataset is refused
rather than overwritten, a duplicated episode or a torn eval.csv row is an error, a resume records
what the run actually is (and warns about the flags it ignores), and a resume with nothing to resume
says where it looked instead of starting afresh."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import pytest
import torch
import yaml
from data_helpers import TOY

from m2r.cli import main
from m2r.data import CollectError, DatasetError, FrameDataset, collect, read_info, split_episodes
from m2r.report import ReportError, load_runs

PRETRAIN = ["--features-dim", "16", "--hidden-dim", "32", "--proj-dim", "16", "--batch-size", "16",
            "--val-batch-size", "16", "--val-fraction", "0.25", "--max-steps", "2", "--val-every", "2",
            "--ckpt-every", "2", "--no-progress-bar", "--log-every-n-steps", "1"]  # fmt: skip
HEADER = "timesteps,mean_return,std_return,mean_length,success_rate"


def toy(out: Path, episodes: int = 3, **kw) -> None:
    collect(TOY, {}, "random", episodes, out, progress=False, fsync=False, **kw)


def cli(capsys: pytest.CaptureFixture, *argv: object) -> tuple[int, str]:
    """``m2r <argv>`` in this process: (exit code, stderr)."""
    code = main([str(a) for a in argv])
    return code, capsys.readouterr().err


# --- pretrain: an existing run is kept unless --overwrite ------------------------------------


def test_pretrain_never_replaces_a_run_without_overwrite(edge_rollouts, tmp_path, capsys) -> None:
    out = tmp_path / "run"
    argv = ["pretrain", "--data", edge_rollouts, "--out", out, *PRETRAIN, "--val-batch-size", "1000"]
    code, err = cli(capsys, *argv)
    assert code == 0
    # 4 held-out episodes of 31 frames: one validation batch of all 124, said in one line and recorded
    assert "m2r pretrain: warning: --val-batch-size 1000 is more than the 124 frames of the 4 held-out" in err
    assert yaml.safe_load((out / "config.yaml").read_text())["val_batch_size"] == 124
    kept = {p: (out / p).read_bytes() for p in ("encoder.pt", "checkpoints/last.ckpt", "config.yaml")}
    code, err = cli(capsys, *argv)
    assert code == 2 and "already holds a pretrain run (encoder.pt, checkpoints/last.ckpt)" in err
    assert all((out / p).read_bytes() == b for p, b in kept.items())
    (out / "probe.json").write_text("{}")  # a probe of the old encoder goes with it
    assert cli(capsys, *argv, "--overwrite", "--seed", "1")[0] == 0
    assert (out / "encoder.pt").read_bytes() != kept["encoder.pt"] and not (out / "probe.json").exists()
    assert yaml.safe_load((out / "config.yaml").read_text())["seed"] == 1
    other = tmp_path / "notes"  # a folder that is not a pretrain run is never replaced
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    code, err = cli(capsys, "pretrain", "--data", edge_rollouts, "--out", other, *PRETRAIN, "--overwrite")
    assert code == 2 and "holds files that are not an m2r pretrain run (notes.txt)" in err
    assert (other / "notes.txt").read_text() == "mine"


def test_pretrain_resume_records_the_checkpoints_options_and_warns_about_flags_it_ignores(
    edge_rollouts, tmp_path, capsys
) -> None:
    out = tmp_path / "run"
    base = ["pretrain", "--data", edge_rollouts, "--out", out, *PRETRAIN]
    assert cli(capsys, *base)[0] == 0
    code, err = cli(capsys, *base, "--resume", "--max-steps", "4", "--lr", "0.5", "--batch-size", "8")
    assert code == 0
    (warning,) = [line for line in err.splitlines() if line.startswith("m2r pretrain: warning:")]
    assert "--lr 0.5 (the run has 0.001)" in warning and "--batch-size 8 (the run has 16)" in warning
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert (config["lr"], config["batch_size"], config["max_steps"]) == (0.001, 16, 4)  # what the run is
    assert "resume" not in config and "overwrite" not in config
    ckpt = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)
    assert ckpt["global_step"] == 4 and ckpt["hyper_parameters"]["lr"] == 0.001


# --- report: a torn eval.csv row -------------------------------------------------------------


def run_folder(root: Path, name: str, rows: str, state: str | None, header: str = HEADER, seed: int = 0) -> Path:
    run = root / name
    run.mkdir(parents=True)
    config = {"env": "m2r/EdgeFollow-v0", "algo": "sac", "mode": "scratch", "obs_mode": "visuotactile", "seed": seed}
    (run / "config.yaml").write_text(yaml.safe_dump(config))
    (run / "eval.csv").write_text(f"{header}\n{rows}")
    if state is not None:
        (run / "status.json").write_text(json.dumps({"state": state, "timesteps": 2000, "total_steps": 2000}))
    return run


@pytest.mark.parametrize("state", ["done", None])
@pytest.mark.parametrize("torn", ["1000,-3", "1000,-3\n", "1000,-3.5,1.0,200\n"])
def test_a_torn_row_of_a_finished_run_is_an_error_naming_the_file_and_line(tmp_path, state, torn) -> None:
    run = run_folder(tmp_path, "r", f"0,-5.0,1.0,200,0.0\n{torn}", state)
    with pytest.raises(ReportError, match=rf"{run / 'eval.csv'} line 3: expected numbers for all 5 columns"):
        load_runs([tmp_path])


def test_only_a_running_runs_last_row_may_be_left_out_with_a_note(tmp_path, capsys) -> None:
    run = run_folder(tmp_path / "a", "r", "0,-5.0,1.0,200,0.0\n1000,-4.0,1.0,200,0.0\n2000,-3", "running")
    (loaded,) = load_runs([tmp_path / "a"]).runs
    assert loaded.timesteps.tolist() == [0, 1000]
    assert loaded.notes == [f"{run / 'eval.csv'} line 4: left out '2000,-3' (2 of the header's 5 columns): the run "
                            "is still running and may be writing it"]  # fmt: skip
    code, err = cli(capsys, "report", tmp_path / "a", "--no-plots", "--milestones", "1000")
    assert code == 0 and f"m2r report: note: {run / 'eval.csv'} line 4: left out '2000,-3'" in err
    run_folder(tmp_path / "b", "r", "0,-5.0,1.0,200,0.0\n1000,-4\n2000,-3.0,1.0,200,0.0\n", "running")
    with pytest.raises(ReportError, match=r"eval.csv line 3: expected numbers"):  # not the last row: an error
        load_runs([tmp_path / "b"])


def test_columns_beyond_the_required_ones_are_read(tmp_path) -> None:
    run_folder(tmp_path, "r", "0,-5.0,1.0,200,0.0,0.1\n1000,-3.0,1.0,200,0.0,\n", "done", f"{HEADER},score")
    (loaded,) = load_runs([tmp_path]).runs
    assert loaded.returns.tolist() == [-5.0, -3.0]


# --- data: an episode held twice ----------------------------------------------------------------


def test_an_episode_held_twice_is_refused_naming_both_files_and_two_collections_mix(tmp_path) -> None:
    toy(tmp_path / "a.h5", seed=1)
    toy(tmp_path / "b.h5", seed=2)
    twice = tmp_path / "twice"
    twice.mkdir()
    for name in ("shard-000-w00.h5", "shard-000-w01.h5"):  # the same shard copied into a folder
        shutil.copy(tmp_path / "a.h5", twice / name)
    first, second = twice / "shard-000-w00.h5", twice / "shard-000-w01.h5"
    message = rf"episode 0 is in both {first} and {second}: the same episode \(seed \d+\) in two files"
    for read in (read_info, split_episodes, FrameDataset):
        with pytest.raises(DatasetError, match=message):
            read(twice)
    with pytest.raises(DatasetError, match=r"the same episode .* in the same file twice"):
        read_info([tmp_path / "a.h5", tmp_path / "." / ".." / tmp_path.name / "a.h5"])
    assert len(read_info(tmp_path / "a.h5").episodes) == 3
    # two collections (here: two seeds) hold different episodes under the same indices: one dataset
    mixed = [tmp_path / "a.h5", tmp_path / "b.h5"]
    episodes = read_info(mixed).episodes
    assert sorted((e.path.name, e.index) for e in episodes) == [(f, i) for f in ("a.h5", "b.h5") for i in range(3)]
    train, val = split_episodes(mixed, val_fraction=0.34)
    assert len(train) == 4 and len(val) == 2
    assert not {(e.path, e.index) for e in train} & {(e.path, e.index) for e in val}
    assert len(FrameDataset(mixed)) == sum(e.num_frames for e in episodes)


# --- collect: a resume records the dataset it continues -----------------------------------------


def test_collect_resume_records_the_datasets_episode_count(tmp_path, capsys) -> None:
    out = tmp_path / "d.h5"
    argv = ["collect", "--env", TOY, "--policy", "random", "--out", out, "--no-progress"]
    assert cli(capsys, *argv, "--episodes", "6")[0] == 0
    code, err = cli(capsys, *argv, "--episodes", "3", "--resume")
    assert code == 0
    assert f"m2r collect: warning: --episodes 3 is ignored: {out} already holds episodes up to index 5" in err
    config = yaml.safe_load(out.with_suffix(".config.yaml").read_text())
    assert config["episodes"] == 6 and "resume" not in config and len(read_info(out).episodes) == 6
    assert cli(capsys, *argv, "--episodes", "8", "--resume")[0] == 0
    assert yaml.safe_load(out.with_suffix(".config.yaml").read_text())["episodes"] == 8
    assert len(read_info(out).episodes) == 8


# --- finetune: a resume keeps the run's config ----------------------------------------------------


def tiny_state_sac(out: Path) -> list[object]:
    """``m2r finetune`` argv of a SAC-state run on 10-step EdgeFollow episodes, without --steps."""
    return ["finetune", "--env", "m2r/EdgeFollow-v0", "--algo", "sac", "--obs-mode", "state", "--out", out,
            "--eval-freq", "10", "--eval-episodes", "1", "--learning-starts", "5", "--batch-size", "8",
            "--buffer-size", "100", "--net-arch", "16", "--env-kwargs", '{"max_episode_steps": 10}']  # fmt: skip


def test_finetune_resume_keeps_the_runs_config_and_warns_about_flags_it_ignores(tmp_path, capsys) -> None:
    out = tmp_path / "run"
    argv = tiny_state_sac(out)
    assert cli(capsys, *argv, "--steps", "10")[0] == 0
    code, err = cli(capsys, *argv, "--steps", "20", "--resume", "--gamma", "0.5")
    assert code == 0 and f"m2r finetune: warning: --resume continues {out} with its saved config; ignored: " in err
    assert "--gamma 0.5 (the run has None)" in err
    # defaults the user did not set are not named: only --gamma differs among the options given
    assert err.count("(the run has") == 1
    config = yaml.safe_load((out / "config.yaml").read_text())
    assert config["gamma"] is None and config["steps"] == 20
    # a resume with only the flags that find the run warns about nothing it ignores (the defaults of
    # --batch-size, --net-arch, ... differ from the run's, but the user did not set them)
    code, err = cli(capsys, "finetune", "--env", "m2r/EdgeFollow-v0", "--algo", "sac", "--obs-mode", "state",
                    "--out", out, "--steps", "30", "--resume")  # fmt: skip
    assert code == 0 and "ignored" not in err


def test_finetune_resume_takes_a_lower_steps_target_and_keeps_the_runs_own_when_not_given(tmp_path, capsys) -> None:
    out = tmp_path / "run"
    argv = tiny_state_sac(out)
    assert cli(capsys, *argv, "--steps", "10")[0] == 0
    status, config = out / "status.json", out / "config.yaml"
    # as if a 40-step run had stopped after its checkpoint at 10
    status.write_text(status.read_text().replace('"done"', '"running"'))
    config.write_text(yaml.safe_dump({**yaml.safe_load(config.read_text()), "steps": 40}))  # not the episode limit
    resume = ["finetune", "--out", out, "--resume"]  # the run folder is enough: env, algo, ... from its config
    code, err = cli(capsys, *resume, "--steps", "20")  # the user lowers the target: 20, not 40
    assert code == 0 and "ignored" not in err
    assert yaml.safe_load(config.read_text())["steps"] == 20
    assert json.loads(status.read_text()) | {"updated": None} == {
        "state": "done", "timesteps": 20, "total_steps": 20, "updated": None}  # fmt: skip
    assert [r.split(",")[0] for r in (out / "eval.csv").read_text().splitlines()[1:]] == ["0.0", "10.0", "20.0"]
    # without --steps the run keeps its own target (20), not the library default (100000); so does the API
    assert cli(capsys, *resume)[0] == 0
    assert yaml.safe_load(config.read_text())["steps"] == 20 and json.loads(status.read_text())["timesteps"] == 20
    from m2r.rl import finetune

    finetune(out=str(out), resume=True)
    assert yaml.safe_load(config.read_text())["steps"] == 20 and json.loads(status.read_text())["timesteps"] == 20
    # nor a preset's steps (the same command plus --resume): only --steps sets a new target; the preset's
    # other options are still named where the run differs
    preset = tmp_path / "preset.yaml"
    preset.write_text("steps: 40\ngamma: 0.5\n")
    code, err = cli(capsys, *resume, "--config", preset)
    assert code == 0 and "ignored: --gamma 0.5 (the run has None)" in err and "steps" not in err
    assert yaml.safe_load(config.read_text())["steps"] == 20 and json.loads(status.read_text())["timesteps"] == 20


def test_finetune_without_env_or_algo_says_what_it_needs_and_makes_no_folder(tmp_path, capsys) -> None:
    code, err = cli(capsys, "finetune", "--algo", "sac", "--obs-mode", "state", "--out", tmp_path / "run")
    assert code == 2 and "needs --env (or --resume --out RUN, which takes --env and --algo from" in err
    code, err = cli(capsys, "finetune", "--obs-mode", "state", "--runs-dir", tmp_path, "--resume")
    assert code == 2 and "needs --env and --algo" in err
    assert not (tmp_path / "run").exists()


# --- --resume with nothing to resume ----------------------------------------------------------------


def test_resume_with_nothing_to_resume_refuses_and_says_where_it_looked(tmp_path, monkeypatch, capsys) -> None:
    here, elsewhere = tmp_path / "here", tmp_path / "elsewhere"
    here.mkdir()
    elsewhere.mkdir()
    monkeypatch.chdir(here)
    assert cli(capsys, "collect", "--env", TOY, "--policy", "random", "--episodes", "2", "--out", "d.h5")[0] == 0
    monkeypatch.chdir(elsewhere)  # the saved config's relative --out now points here
    code, err = cli(capsys, "collect", "--config", here / "d.config.yaml", "--resume")
    assert code == 2
    assert f"m2r collect: error: --resume: nothing to resume at {elsewhere / 'd.h5'} (--out d.h5 taken from the " \
           f"current folder {elsewhere})" in err  # fmt: skip
    code, err = cli(capsys, "finetune", "--env", "m2r/EdgeFollow-v0", "--algo", "sac", "--out", "run", "--resume")
    assert code == 2 and f"--resume: nothing to resume at {elsewhere / 'run'} (relative: taken from the" in err
    assert list(elsewhere.iterdir()) == []  # nothing was started


# --- --overwrite replaces only what m2r wrote -------------------------------------------------------


def test_overwrite_replaces_only_m2r_datasets_and_runs(tmp_path, capsys) -> None:
    text, foreign = tmp_path / "notes.h5", tmp_path / "foreign.h5"
    text.write_text("mine")
    with h5py.File(foreign, "w") as f:
        f["x"] = [1, 2, 3]
    before = foreign.read_bytes()
    with pytest.raises(CollectError, match=rf"refusing to overwrite {text}: it is not an m2r dataset"):
        toy(text, overwrite=True)
    with pytest.raises(CollectError, match=r"it is not an m2r dataset .*not an m2r rollout file"):
        toy(foreign, overwrite=True)
    with pytest.raises(CollectError, match="refusing to resume"):
        toy(foreign, resume=True)
    assert text.read_text() == "mine" and foreign.read_bytes() == before
    folder = tmp_path / "folder"  # shards would sit beside a file that readers take as one of them
    folder.mkdir()
    shutil.copy(foreign, folder / "mine.h5")
    with pytest.raises(CollectError, match=r"holds .h5 files that are not shards of a collection \(mine.h5\)"):
        toy(folder, overwrite=True)
    runs = tmp_path / "runs"
    runs.mkdir()
    (runs / "notes.txt").write_text("mine")
    code, err = cli(capsys, "finetune", "--env", "m2r/EdgeFollow-v0", "--algo", "sac", "--out", runs, "--overwrite")
    assert code == 2 and "holds files that are not an m2r finetune run (notes.txt)" in err
    assert (runs / "notes.txt").read_text() == "mine"
