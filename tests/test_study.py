"""``m2r study``: the smoke study (studies/smoke.yaml) run for real with 2 workers, rerun, refused when its
settings change under an existing folder, killed with SIGKILL mid-study and finished by a rerun, run on a
local Ray, and reported byte-identically. One run of the study is shared by the tests (module scope)."""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml
from model_helpers import assert_same_weights

from m2r.cli import main
from m2r.run_folder import EPISODES_FILE, EVAL_FILE, MODEL_FILE, read_eval_csv, run_state
from m2r.study import StudyError

REPO = Path(__file__).resolve().parents[1]
SMOKE = REPO / "studies" / "smoke.yaml"
STATES = ("done", "running", "partial", "missing", "conflict")


def _env() -> dict[str, str]:
    """This environment, with this checkout's m2r first on the path (the study's subprocesses inherit it)."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), *filter(None, env.get("PYTHONPATH", "").split(os.pathsep))])
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def _command(*args: str) -> list[str]:
    return [sys.executable, "-m", "m2r", "study", *args]


def _study(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(_command(*args), cwd=REPO, env=_env(), capture_output=True, text=True, timeout=600)


def _load(out: Path, file: Path = SMOKE):
    from m2r.cli.study import stage_parsers
    from m2r.study import load_study

    return load_study(file, stage_parsers(), out=out)


def _files(root: Path) -> dict[str, tuple[int, int]]:
    """Every file under ``root``: (size, mtime in ns), to tell that nothing was written."""
    return {str(p.relative_to(root)): (p.stat().st_size, p.stat().st_mtime_ns) for p in root.rglob("*") if p.is_file()}


def _rows(run: Path) -> list[dict[str, float]]:
    """eval.csv's rows without the wall clock."""
    return [{k: v for k, v in row.items() if k != "wall_clock"} for row in read_eval_csv(run / EVAL_FILE)]


def _table(text: str) -> dict[str, tuple[str, str]]:
    """The plan table's rows: job folder -> (state, progress)."""
    rows = {}
    for line in text.splitlines():
        cells = [c for c in line.split("  ") if c.strip()]
        if len(cells) >= 4 and cells[2].strip() in STATES:
            rows[cells[0].strip()] = (cells[2].strip(), cells[3].strip())
    return rows


def _check_eval_files(run: Path) -> list[float]:
    """eval.csv and eval_episodes.csv parse whole (no torn row) with no repeated evaluation; returns the steps."""
    with (run / EVAL_FILE).open() as fh:
        rows = list(csv.reader(fh))
    assert all(len(r) == len(rows[0]) for r in rows), f"{run / EVAL_FILE}: a torn row"
    steps = [row["timesteps"] for row in read_eval_csv(run / EVAL_FILE)]
    assert steps == sorted(set(steps)), f"{run / EVAL_FILE}: repeated or unordered evaluations {steps}"
    episodes = [(r["timesteps"], r["episode"]) for r in read_eval_csv(run / EPISODES_FILE)]
    assert len(episodes) == len(set(episodes)) and {t for t, _ in episodes} == set(steps)
    return steps


@pytest.fixture(scope="module")
def smoke(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """studies/smoke.yaml run uninterrupted with 2 workers: (its folder, what the command printed)."""
    out = tmp_path_factory.mktemp("study") / "smoke"
    proc = _study("run", str(SMOKE), "--workers", "2", "--out", str(out))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return out, proc.stdout


def test_the_smoke_study_runs_every_job_with_two_workers(smoke) -> None:
    out, printed = smoke
    study = _load(out)
    assert [j.stage for j in study.jobs] == ["collect", "pretrain"] + ["finetune"] * 4
    lines = [line for line in printed.splitlines() if line.startswith("[")]
    assert len(lines) == 6 and all(" done " in line for line in lines), printed
    assert all("ETA" in line for line in lines[:-1]) and lines[-1].endswith("study done")
    assert all("/s)" in line for line in lines), "each finished job prints its rate"
    from m2r.study.runner import study_states

    assert {s.state for s in study_states(study, out).values()} == {"done"}
    frozen = [j for j in study.jobs if j.stage == "finetune" and j.options["mode"] == "frozen"]
    assert len(frozen) == 2 and all(j.deps == (study.jobs[1].folder,) for j in frozen)
    for job in study.jobs[2:]:
        assert _check_eval_files(out / job.folder) == [0.0, 100.0, 200.0]
    # a job's files name the study's folders relative to it: nothing absolute, nothing of where it ran
    for path in [*out.glob("jobs/**/*.yaml"), *out.glob("**/config.yaml")]:
        text = path.read_text()
        assert str(out) not in text and str(REPO) not in text, path
    config = yaml.safe_load((out / frozen[0].folder / "config.yaml").read_text())
    assert config["encoder"] == f"{study.jobs[1].folder}/encoder.pt" and config["out"] == frozen[0].folder


def test_a_finished_study_reruns_as_a_no_op(smoke, capsys) -> None:
    out, _ = smoke
    before = _files(out)
    assert main(["study", "run", str(SMOKE), "--workers", "2", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "nothing to do: every job is done" in printed
    assert {state for state, _ in _table(printed).values()} == {"done"}
    assert _files(out) == before


def test_only_runs_the_named_jobs_and_what_they_still_need(smoke, tmp_path, capsys) -> None:
    """``--only NAME``: a dataset alone; a grid with the encoder and dataset it needs, and without them once its
    runs are done; a name the file lacks is one line naming the names it has."""
    study = _load(tmp_path / "only")
    assert main(["study", "run", str(SMOKE), "--only", "datasets/edge", "--out", str(tmp_path / "only")]) == 0
    capsys.readouterr()
    dataset, encoder, *runs = study.jobs
    assert (tmp_path / "only" / dataset.folder).is_dir() and not (tmp_path / "only" / encoder.folder).exists()
    assert main(["study", "status", str(SMOKE), "--only", "runs/edge", "--out", str(tmp_path / "only")]) == 0
    plan = _table(capsys.readouterr().out)
    assert list(plan) == [job.folder for job in study.jobs]  # the runs, and the encoder of the frozen ones
    assert plan[dataset.folder][0] == "done" and {plan[j.folder][0] for j in runs} == {"missing"}
    done, _ = smoke
    assert main(["study", "run", str(SMOKE), "--only", "edge", "--dry-run", "--out", str(done)]) == 0
    assert set(_table(capsys.readouterr().out)) == {job.folder for job in study.jobs}  # the name of all three kinds
    (done / dataset.folder).rename(tmp_path / "moved")  # the dataset gone: the done runs do not need it again
    try:
        assert main(["study", "status", str(SMOKE), "--only", "runs/edge", "--out", str(done)]) == 0
        assert list(_table(capsys.readouterr().out)) == [job.folder for job in runs]
    finally:
        (tmp_path / "moved").rename(done / dataset.folder)
    assert main(["study", "run", str(SMOKE), "--only", "nope", "--out", str(done)]) == 2
    assert "--only nope: no dataset, encoder, run or probe grid of that name; the file has datasets/edge, " \
           "encoders/edge, runs/edge" in capsys.readouterr().err  # fmt: skip


def test_a_changed_setting_is_refused_for_an_existing_folder(smoke, tmp_path, capsys) -> None:
    out, _ = smoke
    changed = tmp_path / "smoke.yaml"
    changed.write_text(SMOKE.read_text().replace("eval_episodes: 1", "eval_episodes: 2"))
    before = _files(out)
    assert main(["study", "run", str(changed), "--workers", "2", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("m2r study: error: ") and "\n" not in err
    assert "eval_episodes: 1 → 2" in err and "holds another job's settings" in err and "nothing was changed" in err
    assert _files(out) == before


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (
            ("    eval_freq: 100\n", "    eval_freq: 100\n    gama: 0.9\n"),
            r"runs 'edge': unknown m2r finetune option 'gama'",
        ),
        (("    dataset: edge\n", "    dataset: edgy\n"), r"encoder 'edge': dataset 'edgy' is not one of"),
        (("    encoder: edge\n", "    encoder: other\n"), r"encoder 'other' is not one of the study's encoders"),
        (("    episodes: 3\n", "    episodes: 3\n    out: here\n"), r"dataset 'edge': out is set by the study"),
        (("algo: [m2curl_sac, sac]", "algo: [m2curl_sac, sacc]"), r"algo='sacc' is not one of"),
        (("match: {algo: sac}", "match: {algo: ppo}"), r"overrides\[0\] matches no cell"),
    ],
)
def test_a_bad_study_file_is_one_line_naming_file_job_and_key(tmp_path, capsys, edit, match) -> None:
    bad = tmp_path / "bad.yaml"
    text = SMOKE.read_text()
    assert edit[0] in text
    bad.write_text(text.replace(edit[0], edit[1]))
    assert main(["study", "run", str(bad), "--dry-run", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"m2r study: error: {bad}: ") and "\n" not in err
    assert re.search(match, err), err
    assert not (tmp_path / "out").exists()


def test_the_report_is_regenerated_byte_identical(smoke, capsys) -> None:
    out, _ = smoke
    assert main(["study", "report", str(SMOKE), "--out", str(out)]) == 0
    first = {p.name: p.read_bytes() for p in (out / "report").iterdir()}
    assert main(["study", "report", str(SMOKE), "--out", str(out)]) == 0
    assert {p.name: p.read_bytes() for p in (out / "report").iterdir()} == first
    assert set(first) == {"report.md", "report.csv", "curves_EdgeFollow-v0.png"}
    md = first["report.md"].decode()
    assert "M2CURL-SAC (joint)" in md and "SAC (frozen)" in md and str(out) not in md
    capsys.readouterr()


def test_kill_9_mid_study_then_the_same_command_finishes_it(smoke, tmp_path, capsys) -> None:
    """SIGKILL of the study process at its first run checkpoint: its jobs die with it; the plan then lists
    done, partial and missing jobs; rerunning finishes the study with the uninterrupted run's evaluations,
    a resumed run's too (its checkpoint carries the generators, observation and env episodes)."""
    from m2r.study.jobs import is_running

    reference, _ = smoke
    out = tmp_path / "killed"
    study = _load(out)
    with (tmp_path / "first.log").open("w") as log:
        proc = subprocess.Popen(_command("run", str(SMOKE), "--workers", "2", "--out", str(out)), cwd=REPO,
                                env=_env(), stdout=log, stderr=subprocess.STDOUT)  # fmt: skip
    deadline = time.monotonic() + 300
    runs = [out / j.folder for j in study.jobs if j.stage == "finetune"]
    while not any((r / MODEL_FILE).exists() and run_state(r) != "done" for r in runs):
        assert proc.poll() is None, "the study ended before a run saved its first checkpoint"
        assert time.monotonic() < deadline, "no run checkpoint in time"
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    deadline = time.monotonic() + 60  # the jobs' processes die with the study (they hold their logs locked)
    while any(is_running(j, out) for j in study.jobs):
        assert time.monotonic() < deadline, "a job of the killed study is still running"
        time.sleep(0.05)
    kept = {}  # run folder -> the steps its checkpoint holds (None: no checkpoint, the run starts again)
    for run in runs:
        if (run / MODEL_FILE).exists():
            kept[run.name] = json.loads((run / "status.json").read_text())["timesteps"]
        else:
            kept[run.name] = None

    assert main(["study", "run", str(SMOKE), "--dry-run", "--out", str(out)]) == 0
    plan = _table(capsys.readouterr().out)
    assert {"done", "partial", "missing"} <= {state for state, _ in plan.values()}, plan
    assert plan[study.jobs[0].folder][0] == "done"
    assert main(["study", "status", str(SMOKE), "--out", str(out)]) == 0
    status = _table(capsys.readouterr().out)
    assert any(state == "partial" and progress.endswith("/200 env steps") for state, progress in status.values())

    proc2 = _study("run", str(SMOKE), "--workers", "2", "--out", str(out))
    assert proc2.returncode == 0, proc2.stdout + proc2.stderr
    from m2r.study.runner import study_states

    assert {s.state for s in study_states(study, out).values()} == {"done"}
    for job in study.jobs[2:]:
        run, ref = out / job.folder, reference / job.folder
        assert _check_eval_files(run) == _check_eval_files(ref)
        assert _rows(run) == _rows(ref), job.folder
        assert read_eval_csv(run / EPISODES_FILE) == read_eval_csv(ref / EPISODES_FILE), job.folder
        assert_same_weights(run, ref)
    resumed = [job for job in study.jobs[2:] if kept[(out / job.folder).name] is not None]
    assert resumed and all("--resume" in (out / job.log_file).read_text() for job in resumed)
    from m2r.data.reader import read_info

    assert sorted(e.index for e in read_info(out / study.jobs[0].folder).episodes) == [0, 1, 2]


def test_the_smoke_study_on_a_local_ray(smoke, tmp_path, capsys) -> None:
    ray = pytest.importorskip("ray")
    reference, _ = smoke
    out = tmp_path / "ray"
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        code = main(["study", "run", str(SMOKE), "--backend", "ray", "--out", str(out)])
    finally:
        ray.shutdown()
    printed = capsys.readouterr().out
    assert code == 0, printed
    assert "on ray" in printed and printed.count("] done ") == 6
    study = _load(out)
    for job in study.jobs[2:]:  # each job is the same command in a fresh process: the same evaluations
        assert _rows(out / job.folder) == _rows(reference / job.folder), job.folder
    assert main(["study", "report", str(SMOKE), "--out", str(out)]) == 0
    assert main(["study", "report", str(SMOKE), "--out", str(reference)]) == 0
    for name in ("report.md", "report.csv"):
        assert (out / "report" / name).read_bytes() == (reference / "report" / name).read_bytes()


def test_a_study_files_out_is_its_folder_relative_to_the_file(tmp_path) -> None:
    file = tmp_path / "studies" / "mine.yaml"
    file.parent.mkdir()
    file.write_text(SMOKE.read_text().replace("name: smoke\n", "name: smoke\nout: mine\n"))
    assert _load(None, file).out == file.parent / "mine"
    assert _load(tmp_path / "elsewhere", file).out == tmp_path / "elsewhere"  # --out wins
    assert _load(None).out == Path("data/studies/smoke")  # no out: data/studies/<name>
    file.write_text(SMOKE.read_text().replace("name: smoke\n", "name: smoke\nout: [a]\n"))
    with pytest.raises(StudyError, match=r"out=\['a'\]: expected a folder"):
        _load(None, file)


def test_a_text_the_command_line_reads_as_a_list_is_that_list(tmp_path) -> None:
    """``net_arch: 64 64`` is the list ``m2r finetune --net-arch '64 64'`` saves, so the run's folder matches."""
    file = tmp_path / "mine.yaml"
    for given in ("64 64", "[64, 64]"):
        file.write_text(SMOKE.read_text().replace("    net_arch: [32, 32]\n", f"    net_arch: {given}\n"))
        runs = [j for j in _load(None, file).jobs if j.stage == "finetune"]
        assert runs and all(j.options["net_arch"] == [64, 64] for j in runs)
    file.write_text(SMOKE.read_text().replace("    net_arch: [32, 32]\n", "    net_arch: 64 x\n"))
    with pytest.raises(StudyError, match=r"runs 'edge'.*net_arch='64 x'"):
        _load(None, file)


def test_an_encoder_on_several_datasets_needs_each_and_reads_them_all(tmp_path) -> None:
    text = SMOKE.read_text()
    second = "datasets:\n  random:\n    config: edge_follow_expert\n    policy: random\n    episodes: 3\n"
    file = tmp_path / "two.yaml"
    file.write_text(text.replace("datasets:\n", second).replace("    dataset: edge\n", "    dataset: [edge, random]\n"))
    study = _load(tmp_path / "out", file)
    encoder = next(j for j in study.jobs if j.stage == "pretrain")
    datasets = [j.folder for j in study.jobs if j.stage == "collect"]
    assert encoder.deps == tuple(reversed(datasets)) and encoder.options["data"] == list(encoder.deps)
    single = next(j for j in _load(tmp_path / "out").jobs if j.stage == "pretrain")
    assert single.options["data"] == single.deps[0]  # one dataset: a path, as m2r pretrain --data records it
    file.write_text(text.replace("    dataset: edge\n", "    dataset: [edge, other]\n"))
    with pytest.raises(StudyError, match=r"encoder 'edge': dataset 'other' is not one of"):
        _load(tmp_path / "out", file)


SAC0 = "run: edge, algo: sac, seed: 0"  # the smoke study's run of SAC on its frozen encoder, seed 0
PLAYED = "  played:\n    config: edge_follow_expert\n    policy: {%s}\n    episodes: 1\n    max_episode_steps: 30\n"


def _played(text: str, ref: str) -> str:
    """The study ``text`` with a dataset ``played`` collected by the final policy ``ref`` names."""
    return text.replace("datasets:\n", "datasets:\n" + PLAYED % ref, 1)


def test_a_dataset_plays_a_runs_final_policy_after_that_run(smoke, tmp_path, capsys) -> None:
    """``policy: {run: GRID, seed: 0, ...}`` names the one cell's model.zip and needs that run: it is resolved and
    run after it, whatever the file's order; a cell that matches none or several runs, a cycle, a grid the file
    lacks are errors naming them."""
    file = tmp_path / "played.yaml"
    file.write_text(_played(SMOKE.read_text(), "run: edge, algo: sac, seed: 1"))
    study = _load(tmp_path / "out", file)
    played = study.job(next(j.folder for j in study.jobs if j.group == "played"))
    run = next(j for j in study.jobs if j.stage == "finetune" and j.options["algo"] == "sac" and j.options["seed"] == 1)
    assert played.options["policy"] == f"{run.folder}/model.zip" and played.deps == (run.folder,)
    assert study.jobs.index(run) < study.jobs.index(played) and study.jobs[-1] is played
    assert [j.folder for j in _load(tmp_path / "out").jobs] == [j.folder for j in study.jobs if j is not played]
    # the smoke study's finished runs, and the one dataset left to collect, by that run's policy
    done, _ = smoke
    out = tmp_path / "out"
    shutil.copytree(done, out)
    assert main(["study", "run", str(file), "--only", "played", "--out", str(out)]) == 0
    assert "[1/1] done datasets/played" in capsys.readouterr().out
    from m2r.data import read_info

    info = read_info(out / played.folder)
    assert len(info.episodes) == 1 and info.meta.collector["policy"] == f"{run.folder}/model.zip"
    for ref, match in [
        ("run: edge, algo: sac, seed: 5", r"none of grid edge's 4 run\(s\) match \{'algo': 'sac', 'seed': 5\}"),
        ("run: edge, seed: 0", r"2 of grid edge's 4 run\(s\) match \{'seed': 0\}; give the options"),
        ("run: edges, seed: 0", r"run 'edges' is not one of the study's run grids \(edge\)"),
        ("run: edge, sed: 0", r"policy: unknown m2r finetune option 'sed'"),
        ("seed: 0", r"policy: expected \{run: <run grid>"),
    ]:
        file.write_text(_played(SMOKE.read_text(), ref))
        with pytest.raises(StudyError, match=match):
            _load(None, file)
    # a cycle: the frozen runs' encoder learns from the dataset their policy plays
    cyclic = _played(SMOKE.read_text(), SAC0).replace("dataset: edge\n", "dataset: played\n")
    file.write_text(cyclic)
    with pytest.raises(StudyError, match=r"datasets/played -> runs/edge -> encoders/edge -> datasets/played: each "
                                         r"needs the next, so none can run first"):  # fmt: skip
        _load(None, file)


def test_a_dataset_plays_another_studys_run_once_that_run_is_done(smoke, tmp_path, capsys) -> None:
    """``policy: {study: FILE, run: GRID, ...}``: the other study's run, by a path relative to this study's
    folder; this study refuses to start while that run is not done or has no model.zip, saying how to get it."""
    done, _ = smoke
    (tmp_path / "smoke.yaml").write_text(SMOKE.read_text().replace("name: smoke\n", "name: smoke\nout: smoke\n"))
    file = tmp_path / "mine.yaml"
    file.write_text("name: mine\nout: mine\n" + _played("datasets:\n", f"study: smoke.yaml, {SAC0}"))
    study = _load(None, file)
    (played,) = study.jobs
    run = next(j for j in _load(None, tmp_path / "smoke.yaml").jobs if j.stage == "finetune"
               and j.options["algo"] == "sac" and j.options["seed"] == 0)  # fmt: skip
    assert played.options["policy"] == f"../smoke/{run.folder}/model.zip" and played.deps == ()
    (moved,) = _load(tmp_path / "deep" / "out", file).jobs  # --out elsewhere: the same job, the path from there
    assert moved.folder == played.folder and moved.options["policy"] == f"../../smoke/{run.folder}/model.zip"
    assert main(["study", "run", str(file)]) == 2
    err = capsys.readouterr().err
    assert f"plays the final policy of {run.folder} ({tmp_path / 'smoke.yaml'}), which is missing: run m2r study " \
           f"run {tmp_path / 'smoke.yaml'} --only edge first" in err and not (tmp_path / "mine").exists()  # fmt: skip
    shutil.copytree(done, tmp_path / "smoke")
    model = tmp_path / "smoke" / run.folder / MODEL_FILE
    model.rename(tmp_path / "model.zip")
    assert main(["study", "run", str(file)]) == 2
    assert f"which is done but has no model.zip (a committed run keeps only its small files): to train it again, " \
           f"move {tmp_path / 'smoke' / run.folder} away and run m2r study run {tmp_path / 'smoke.yaml'} --only " \
           "edge" in capsys.readouterr().err  # fmt: skip
    (tmp_path / "model.zip").rename(model)
    assert main(["study", "run", str(file)]) == 0
    from m2r.data import read_info

    assert len(read_info(tmp_path / "mine" / played.folder).episodes) == 1
    (tmp_path / "mine.yaml").write_text(file.read_text().replace("study: smoke.yaml", "study: mine.yaml"))
    with pytest.raises(StudyError, match=r"study mine.yaml is this study, or one that names a run of it"):
        _load(None, file)


def test_a_study_imports_an_env_module_only_when_trusted(tmp_path) -> None:
    """A study file naming a ``module:EnvId`` env is a file naming code: its jobs refuse to import the module
    unless ``m2r study run --trust-env-module`` says to, as a preset's env is refused without it."""
    file = tmp_path / "toy.yaml"
    file.write_text("name: toy\nout: toy\ndatasets:\n  toy: {env: 'data_toy_env:ToyDict-v0', policy: random, "
                    "episodes: 2, workers: 1, seed: 0}\n")  # fmt: skip
    env = _env()
    env["PYTHONPATH"] = os.pathsep.join([str(REPO / "tests"), env["PYTHONPATH"]])
    run = lambda *flags: subprocess.run(_command("run", str(file), *flags), cwd=tmp_path, env=env,  # noqa: E731
                                        capture_output=True, text=True, timeout=300)  # fmt: skip
    refused = run()
    assert refused.returncode != 0
    log = next((tmp_path / "toy" / "logs").rglob("*.log")).read_text()
    assert "data_toy_env" in log and "--trust-env-module" in log
    trusted = run("--trust-env-module")
    assert trusted.returncode == 0, trusted.stdout + trusted.stderr
    from m2r.data.reader import read_info

    assert len(read_info(next((tmp_path / "toy" / "datasets").iterdir())).episodes) == 2


def test_estimates_use_every_timed_job_and_the_encoders_architecture(tmp_path) -> None:
    """A job's cost is estimated from the study's finished jobs of its kind, also those ``--only`` leaves out; a
    CURL encoder's from CURL encoders (five times a NatureCNN's cost), before any, from any encoder's."""
    from m2r.study.progress import measured_rates, rate_of
    from m2r.study.runner import select_jobs

    file = tmp_path / "two.yaml"
    curl = "  curl:\n    config: curl-encoder\n    dataset: edge\n    max_steps: 10\n"
    curl2 = curl.replace("curl:", "curl2:") + "    seed: 1\n"
    file.write_text(SMOKE.read_text().replace("runs:\n", curl + curl2 + "\nruns:\n"))
    study = _load(tmp_path / "out", file)
    nature, curl1, curl2 = (next(j for j in study.jobs if j.slot == f"encoders/{n}") for n in ("edge", "curl", "curl2"))
    assert (nature.options["architecture"], curl1.options["architecture"]) == ("nature", "curl")

    def timed(job, work: int, seconds: float) -> None:
        path = study.out / job.timing_file
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps({"seconds": seconds, "unit": "steps", "work": work}))

    timed(nature, 10, 5.0)
    assert rate_of(curl2, measured_rates(study.jobs, study.out)) == (2.0, True)  # any encoder's, before a CURL one's
    timed(curl1, 10, 50.0)
    only = select_jobs(study, ["curl2"])
    assert nature not in only.jobs and curl1 not in only.jobs
    rates = measured_rates(only.timed_jobs, study.out)
    assert rate_of(curl2, rates) == (pytest.approx(0.2), True) and rate_of(nature, rates) == (2.0, True)


def test_one_report_of_several_may_go_without_a_name(tmp_path) -> None:
    from m2r.study.report_spec import parse_reports

    grids, file = {"a": [1000]}, tmp_path / "s.yaml"
    main, named = parse_reports([{"milestones": [1000]}, {"name": "x", "grids": ["a"]}], grids, file)
    assert (main.folder, named.folder) == ("report", "report/x")  # the main report, and one under it
    with pytest.raises(StudyError, match=r"report\[1\]: one report of several may go without a name"):
        parse_reports([{}, {}], grids, file)


def test_the_jobs_another_process_runs_and_those_that_need_them_go_last() -> None:
    from types import SimpleNamespace

    from m2r.study.jobs import State
    from m2r.study.runner import held_last

    jobs = [SimpleNamespace(folder=f, deps=d) for f, d in [("data", ()), ("enc", ("data",)), ("run_a", ("enc",)),
                                                           ("other", ()), ("run_b", ("other",))]]  # fmt: skip
    states = {j.folder: State("missing", 0, 1) for j in jobs}
    states["enc"] = State("partial", 0, 1, running=True)  # a second runner pretrains it now
    assert [j.folder for j in held_last(jobs, states)] == ["data", "other", "run_b", "enc", "run_a"]
    states["enc"] = State("partial", 0, 1)
    assert [j.folder for j in held_last(jobs, states)] == ["data", "enc", "run_a", "other", "run_b"]
