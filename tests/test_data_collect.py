"""``m2r collect``: determinism, workers and shards, resume/overwrite, policies, presets, any Dict env."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml
from data_helpers import TOY, assert_same_episode, episodes_by_index, run_m2r

from m2r.checks import parse_env_kwargs
from m2r.data import CollectError, collect, read_info, summarize

PRESETS = sorted((Path(__file__).resolve().parents[1] / "collect").glob("*.yaml"))


def toy(out, episodes=6, **kw):
    return collect(TOY, kw.pop("env_kwargs", {}), kw.pop("policy", "random"), episodes, out, progress=False, **kw)


def assert_same_dataset(a, b) -> None:
    ea, eb = episodes_by_index(a), episodes_by_index(b)
    assert sorted(ea) == sorted(eb)
    for i in ea:
        assert_same_episode(ea[i], eb[i])
        assert ea[i]["attrs"]["seed"] == eb[i]["attrs"]["seed"]


def test_an_env_default_given_or_left_out_is_the_same_dataset(tmp_path):
    """The toy env's image size defaults to 16: a collection that leaves it out and one that gives it make
    shards of one dataset, and either resumes the other; another size is refused."""
    folder = tmp_path / "d"
    folder.mkdir()
    toy(folder / "a.h5", episodes=2, seed=1)
    toy(folder / "b.h5", episodes=2, seed=2, env_kwargs={"image_size": 16})
    assert len(read_info(folder).episodes) == 4
    r = toy(folder / "a.h5", episodes=3, seed=1, resume=True, env_kwargs={"image_size": 16})
    assert (r.skipped, r.episodes) == (2, 1)
    with h5py.File(folder / "a.h5", "r") as f:
        assert json.loads(f.attrs["env_kwargs"]) == {}  # the file keeps what it was given
    with pytest.raises(CollectError, match=r"cannot resume .*a\.h5: it has env_kwargs=.*\"image_size\":16"):
        toy(folder / "a.h5", episodes=4, seed=1, resume=True, env_kwargs={"image_size": 8})


def test_same_seed_same_data_other_seed_other_data(tmp_path):
    toy(tmp_path / "a.h5", seed=11)
    toy(tmp_path / "b.h5", seed=11)
    toy(tmp_path / "c.h5", seed=12)
    assert_same_dataset(tmp_path / "a.h5", tmp_path / "b.h5")
    a, c = episodes_by_index(tmp_path / "a.h5"), episodes_by_index(tmp_path / "c.h5")
    assert not np.array_equal(a[0]["actions"][:2], c[0]["actions"][:2])


def test_cli_workers_progress_and_summary_and_worker_count_does_not_change_the_data(tmp_path):
    single = tmp_path / "one.h5"
    toy(single, episodes=7, seed=4)
    folder = tmp_path / "two"
    proc = run_m2r(
        "collect", "--env", TOY, "--policy", "random", "--episodes", 7, "--workers", 2, "--seed", 4, "--out", folder
    )
    assert sorted(p.name for p in folder.glob("*.h5")) == ["shard-000-w00.h5", "shard-000-w01.h5"]
    assert_same_dataset(single, folder)
    assert "collected 7 episodes" in proc.stdout and "steps/s" in proc.stdout
    assert "dataset" in proc.stdout and f"m2r info {folder}" in proc.stdout
    assert "7/7" in proc.stderr and "steps/s" in proc.stderr  # the progress bar
    config = yaml.safe_load((folder / "config.yaml").read_text())
    assert config["workers"] == 2 and config["seed"] == 4 and config["env"] == TOY


def test_machines_collect_disjoint_slices_that_add_up(tmp_path):
    whole = tmp_path / "whole.h5"
    toy(whole, episodes=10, seed=2)
    sliced = tmp_path / "sliced"
    for i in (2, 0, 1):
        r = toy(sliced, episodes=10, seed=2, shard_index=i, num_shards=3)
        assert r.requested == len(range(i, 10, 3))
    per_shard = [sorted(e.index for e in read_info(p).episodes) for p in sorted(sliced.glob("*.h5"))]
    assert per_shard == [[0, 3, 6, 9], [1, 4, 7], [2, 5, 8]]
    assert_same_dataset(whole, sliced)
    assert {p.name for p in sliced.glob("config*.yaml")} == set()  # the Python API writes no config
    with pytest.raises(CollectError, match="one file"):
        toy(tmp_path / "x.h5", shard_index=0, num_shards=2)
    with pytest.raises(CollectError, match="shard_index"):
        toy(sliced, shard_index=3, num_shards=3)


def test_never_overwrites_silently_resume_extends_overwrite_replaces(tmp_path):
    out = tmp_path / "d.h5"
    toy(out, episodes=4, seed=1)
    before = out.read_bytes()
    with pytest.raises(CollectError, match=r"already holds a dataset.*--resume.*--overwrite"):
        toy(out, episodes=4, seed=1)
    proc = run_m2r("collect", "--env", TOY, "--policy", "random", "--episodes", 4, "--out", out, check=False)
    assert proc.returncode == 2 and "--overwrite" in proc.stderr
    assert out.read_bytes() == before
    with pytest.raises(CollectError, match=r"cannot resume .*seed=1.*seed=2"):
        toy(out, episodes=6, seed=2, resume=True)
    with pytest.raises(CollectError, match=r"cannot resume .*env_kwargs"):
        toy(out, episodes=6, seed=1, resume=True, env_kwargs={"image_size": 8})
    with pytest.raises(CollectError, match=r"cannot resume .*compression='gzip-1'.*compression='lzf'"):
        toy(out, episodes=6, seed=1, resume=True, compression="lzf")
    r = toy(out, episodes=6, seed=1, resume=True)
    assert (r.skipped, r.episodes) == (4, 2)
    fresh = tmp_path / "fresh.h5"
    toy(fresh, episodes=6, seed=1)
    assert_same_dataset(out, fresh)  # resuming gave what one uninterrupted run gives
    r = toy(out, episodes=6, seed=1, resume=True)
    assert (r.skipped, r.episodes) == (6, 0)
    r = toy(out, episodes=3, seed=9, overwrite=True)
    assert r.episodes == 3 and len(read_info(out).episodes) == 3
    # --overwrite of one machine's slice leaves the other machines' shards alone
    folder = tmp_path / "f"
    toy(folder, episodes=4, shard_index=0, num_shards=2)
    toy(folder, episodes=4, shard_index=1, num_shards=2)
    toy(folder, episodes=4, shard_index=1, num_shards=2, overwrite=True)
    assert len(read_info(folder).episodes) == 4
    with pytest.raises(CollectError, match="exclude each other"):
        toy(out, resume=True, overwrite=True)


def test_env_kwargs_from_json_pairs_and_shortcuts(tmp_path):
    assert parse_env_kwargs('{"image_size": 8, "obs_mode": "visual"}') == {"image_size": 8, "obs_mode": "visual"}
    assert parse_env_kwargs("image_size=8, obs_mode=tactile flag=true x=0.5") == {
        "image_size": 8,
        "obs_mode": "tactile",
        "flag": True,
        "x": 0.5,
    }
    assert parse_env_kwargs({"a": 1}) == {"a": 1} and parse_env_kwargs(None) == {}
    with pytest.raises(ValueError, match="not key=value"):
        parse_env_kwargs("image_size")
    out = tmp_path / "t.h5"
    run_m2r(
        "collect",
        "--env",
        TOY,
        "--policy",
        "random",
        "--episodes",
        1,
        "--out",
        out,
        "--env-kwargs",
        "image_size=8",
        "--obs-mode",
        "tactile",
        "--no-progress",
    )
    info = read_info(out)
    assert info.env_kwargs == {"image_size": 8, "obs_mode": "tactile"}
    assert set(info.observation_space.spaces) == {"tactile", "state"}
    assert info.observation_space["tactile"].shape == (8, 8, 1)
    cfg = yaml.safe_load(out.with_suffix(".config.yaml").read_text())
    assert cfg["env_kwargs"] == "image_size=8" and cfg["obs_mode"] == "tactile"


def test_effective_config_reruns_the_same_collection(tmp_path, capsys):
    from m2r.cli import main

    out = tmp_path / "r.h5"
    assert (
        main(
            [
                "collect",
                "--env",
                TOY,
                "--policy",
                "random",
                "--episodes",
                "3",
                "--seed",
                "8",
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        == 0
    )
    again = tmp_path / "again.h5"
    cfg = tmp_path / "r.config.yaml"
    assert main(["collect", "--config", str(cfg), "--out", str(again)]) == 0
    assert_same_dataset(out, again)
    assert "collected 3 episodes" in capsys.readouterr().out


def test_any_dict_env_works_and_a_non_dict_env_is_refused(tmp_path):
    r = collect(TOY, {"obs_mode": "state"}, _factory(), 3, tmp_path / "s.h5", progress=False)
    assert r.episodes == 3
    for ep in episodes_by_index(tmp_path / "s.h5").values():
        state = ep["observations"]["state"]
        np.testing.assert_allclose(ep["actions"], np.clip(-state[:-1, :2] * 2, -1, 1), rtol=1e-6)
    assert read_info(tmp_path / "s.h5").meta.collector["state_source"] == "observation"
    with pytest.raises(CollectError, match="observation space must be a Dict"):
        collect("CartPole-v1", {}, "random", 1, tmp_path / "cp.h5", progress=False)
    with pytest.raises(CollectError, match="cannot import module"):
        collect("no_such_module:Env-v0", {}, "random", 1, tmp_path / "n.h5", progress=False)
    with pytest.raises(CollectError, match="expected expert, random or a path"):
        collect(TOY, {}, "greedy", 1, tmp_path / "g.h5", progress=False)
    with pytest.raises(CollectError, match=r"missing\.zip: no such file"):
        collect(TOY, {}, str(tmp_path / "missing.zip"), 1, tmp_path / "m.h5", progress=False)
    if importlib.util.find_spec("m2r.envs") is not None:
        with pytest.raises(CollectError, match="--policy expert: no scripted expert for ToyDictEnv"):
            collect(TOY, {}, "expert", 1, tmp_path / "e.h5", progress=False)
    assert not list(tmp_path.glob("[gme].h5"))  # refused before anything was written


def _factory():
    from data_toy_env import toy_policy_factory

    return toy_policy_factory


def test_sb3_model_zip_as_policy(tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")
    import gymnasium as gym

    env = gym.make(TOY, obs_mode="state")
    model = sb3.PPO("MultiInputPolicy", env, n_steps=16, batch_size=16, device="cpu", seed=0)
    zip_path = tmp_path / "ppo.zip"
    model.save(zip_path)
    out = tmp_path / "ppo.h5"
    # a zip that is not an m2r finetune model is unpickled, which takes the explicit opt-in
    refused = run_m2r("collect", "--env", TOY, "--policy", zip_path, "--episodes", 1, "--out", out, check=False)
    assert refused.returncode == 2 and "--trust-pickle" in refused.stderr and not out.exists()
    run_m2r(
        "collect",
        "--env",
        TOY,
        "--obs-mode",
        "state",
        "--policy",
        zip_path,
        "--trust-pickle",
        "--deterministic",
        "--episodes",
        2,
        "--out",
        out,
        "--no-progress",
    )
    assert read_info(out).meta.collector["policy"] == str(zip_path)
    for ep in episodes_by_index(out).values():
        obs = {"state": ep["observations"]["state"][:-1]}
        want, _ = model.predict(obs, deterministic=True)
        np.testing.assert_allclose(ep["actions"], want, rtol=1e-5, atol=1e-6)


def test_presets_are_valid_collect_options():
    from m2r.cli import build_parser
    from m2r.config import apply_preset

    assert {p.name for p in PRESETS} >= {
        "edge_follow_expert.yaml",
        "object_push_expert.yaml",
        "surface_follow_vert_expert.yaml",
    }
    for preset in PRESETS:
        args = apply_preset(build_parser(), ["collect", "--config", str(preset)])
        assert args.env.startswith("m2r/") and args.policy == "expert"
        assert args.obs_mode == "visuotactile" and args.image_size == 64 and args.out


@pytest.mark.parametrize("preset", PRESETS, ids=[p.stem for p in PRESETS])
def test_presets_collect_from_the_real_tasks(tmp_path, preset):
    pytest.importorskip("m2r.envs")
    from m2r.cli import main

    out = tmp_path / "real"
    code = main(
        [
            "collect",
            "--config",
            str(preset),
            "--episodes",
            "2",
            "--workers",
            "1",
            "--max-episode-steps",
            "4",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert code == 0
    s = summarize(out)
    assert s["episodes"] == 2 and s["steps"] == 8
    assert s["observations"]["visual"]["shape"] == [64, 64, 3]
    assert s["observations"]["tactile"]["shape"] == [64, 64, 1]
    info = read_info(out)
    assert info.state_names and len(info.state_names) == info.observation_space["state"].shape[0]
    assert info.meta.collector["state_source"] == "info"


def test_bench_data_runs_at_tiny_size(tmp_path, capsys):
    from m2r.cli import main

    md = tmp_path / "bench.md"
    args = ["bench", "data", "--env", TOY, "--image-size", "16", "--episodes", "2", "--repeats", "1",
            "--compressions", "gzip-1", "lzf", "--read-compressions", "gzip-1", "lzf",
            "--batch-size", "8", "--batches", "2", "--workers", "0",
            "--out", str(md)]  # fmt: skip
    assert main(args) == 0
    text = md.read_text()
    needles = ("bare env stepping", "collect + write (gzip-1)", "| lzf |", "RAM (cache=True)", "HDF5/RAM", "Machine:")
    for needle in needles:
        assert needle in text, needle
    assert "| 0 | gzip-1 |" in text and "| 0 | lzf |" in text  # one reading row per read compression
    assert text.strip() in capsys.readouterr().out
    with pytest.raises(SystemExit, match="--read-compressions none: not among"):
        main([*args[:-2], "--read-compressions", "none"])
