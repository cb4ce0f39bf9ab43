"""Nothing m2r reads is unpickled: crafted model zips and replay buffers run no code, at every entry point.

Each crafted file carries a pickle whose unpickling creates a marker file (``open(path, "w")``); a test
checks first that SB3's own loader does create it (the payload is live), then that m2r's entry points
never do: ``m2r.load_encoder``, ``m2r probe --encoder``, ``m2r finetune --encoder``, ``m2r finetune
--resume``, ``m2r eval``, ``m2r collect --policy`` and ``m2r.viz.load_policy``. Also: the safe
loading restores everything SB3's (unpickling) load restored, so a resume continues where the
checkpoint stopped.
"""

from __future__ import annotations

import base64
import json
import pickle
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml

import m2r
from m2r.checkpoint import CheckpointError
from m2r.cli import main
from m2r.rl.build import extractors, make_run_env
from m2r.rl.extractor import M2RExtractor
from m2r.rl.loading import load_model, load_run_checkpoint
from m2r.rl.replay import load_replay_buffer, save_replay_buffer
from m2r.rl.sb3_zip import M2R_ENTRY, read_model_zip

ENV = "m2r/EdgeFollow-v0"
TINY = ["--image-size", "64", "--features-dim", "32", "--net-arch", "32 32", "--hidden-dim", "64", "--proj-dim", "16",
        "--eval-episodes", "1", "--env-kwargs", '{"max_episode_steps": 40}', "--batch-size", "16"]  # fmt: skip
FAMILY = {"sac": ["--learning-starts", "60", "--buffer-size", "500"], "ppo": ["--n-steps", "64", "--n-epochs", "2"]}


class Touch:
    """Unpickling this creates ``path``: the stand-in for arbitrary code."""

    def __init__(self, path: Path) -> None:
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


def payload(marker: Path) -> str:
    return base64.b64encode(pickle.dumps(Touch(marker))).decode()


def craft_zip(
    src: Path,
    dst: Path,
    marker: Path,
    keep_m2r_entry: bool = True,
    keys: tuple[str, ...] = ("observation_space", "evil"),
) -> Path:
    """A copy of the model zip ``src`` whose ``data`` pickles would create ``marker`` (as SB3 stores
    objects: a base64 cloudpickle under ":serialized:"), by default on an entry SB3 needs and an extra one."""
    with zipfile.ZipFile(src) as zin:
        entries = {name: zin.read(name) for name in zin.namelist()}
    data = json.loads(entries["data"])
    for key in keys:
        data[key] = {":type:": "<class 'gymnasium.spaces.dict.Dict'>", ":serialized:": payload(marker)}
    entries["data"] = json.dumps(data).encode()
    if not keep_m2r_entry:
        entries.pop(M2R_ENTRY, None)
    dst.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(dst, "w") as zout:
        for name, blob in entries.items():
            zout.writestr(name, blob)
    return dst


def copy_run(run: Path, dst: Path) -> Path:
    shutil.copytree(run, dst, ignore=shutil.ignore_patterns("tb"))
    return dst


def finetune(runs: Path, algo: str, *extra: str, steps: int = 80, name: str | None = None) -> Path:
    out = runs / (name or algo)
    args = ["finetune", "--env", ENV, "--algo", algo, "--steps", str(steps), "--eval-freq", "40", "--seed", "0",
            "--out", str(out), *TINY, *FAMILY[algo.rsplit("_", 1)[-1]], *extra]  # fmt: skip
    assert main(args) == 0
    return out


@pytest.fixture(scope="module")
def sac_run(tmp_path_factory) -> Path:
    return finetune(tmp_path_factory.mktemp("runs"), "m2curl_sac")


@pytest.fixture(scope="module")
def ppo_run(tmp_path_factory) -> Path:
    return finetune(tmp_path_factory.mktemp("runs"), "m2curl_ppo")


def test_the_crafted_zip_is_live_for_sb3_and_inert_for_m2r(sac_run, tmp_path) -> None:
    from stable_baselines3.common.save_util import load_from_zip_file

    marker = tmp_path / "pwned"
    crafted = craft_zip(sac_run / "model.zip", tmp_path / "model.zip", marker)
    load_from_zip_file(crafted, device="cpu")  # SB3's reading: the pickle runs
    assert marker.exists(), "the crafted zip's pickle does not run: the tests below would prove nothing"
    marker.unlink()
    z = read_model_zip(crafted)
    assert {"observation_space", "evil", "policy_kwargs", "_last_obs"} <= set(z.serialized)
    assert "evil" not in z.data and z.data["num_timesteps"] == 80
    assert not marker.exists()


def test_load_encoder_runs_no_pickle(sac_run, tmp_path) -> None:
    marker = tmp_path / "pwned"
    reference = m2r.load_encoder(sac_run / "model.zip").state_dict()
    # m2r's zip with its m2r.json: loads anywhere, from tensors alone
    alone = craft_zip(sac_run / "model.zip", tmp_path / "alone" / "model.zip", marker)
    # a zip m2r wrote before m2r.json, in its run folder: the model is rebuilt from config.yaml
    run = copy_run(sac_run, tmp_path / "run")
    craft_zip(sac_run / "model.zip", run / "model.zip", marker, keep_m2r_entry=False)
    for path in (alone, run / "model.zip"):
        loaded = m2r.load_encoder(path).state_dict()
        assert loaded.keys() == reference.keys() and all(torch.equal(loaded[k], reference[k]) for k in reference)
    # no m2r.json and no config.yaml: the architecture is only in the pickles, so it is refused
    foreign = craft_zip(sac_run / "model.zip", tmp_path / "foreign" / "model.zip", marker, keep_m2r_entry=False)
    with pytest.raises(CheckpointError, match=r"foreign/model\.zip: .*neither m2r's m2r\.json.*allow_pickle=True"):
        m2r.load_encoder(foreign)
    assert not marker.exists()
    # the explicit opt-in does unpickle (and so runs the file's code): what its documentation warns of
    foreign = craft_zip(sac_run / "model.zip", foreign, marker, keep_m2r_entry=False, keys=("evil",))
    loaded = m2r.load_encoder(foreign, allow_pickle=True).state_dict()
    assert marker.exists() and all(torch.equal(loaded[k], reference[k]) for k in reference)


def test_a_pickle_in_a_pth_entry_is_refused(sac_run, tmp_path) -> None:
    marker = tmp_path / "pwned"
    crafted = craft_zip(sac_run / "model.zip", tmp_path / "model.zip", marker)
    with zipfile.ZipFile(crafted, "a") as zf, zf.open("evil.pth", "w") as fh:
        torch.save({"x": Touch(marker)}, fh)
    with pytest.raises(CheckpointError, match=r"model\.zip: its 'evil\.pth' entry is not a weights-only torch file"):
        m2r.load_encoder(crafted)
    assert not marker.exists()


def test_probe_runs_no_pickle(sac_run, edge_rollouts, tmp_path, capsys) -> None:
    marker = tmp_path / "pwned"
    crafted = craft_zip(sac_run / "model.zip", tmp_path / "model.zip", marker)
    assert main(["probe", "--encoder", str(crafted), "--data", str(edge_rollouts), "--val-fraction", "0.25"]) == 0
    assert "linear probe of" in capsys.readouterr().out
    foreign = craft_zip(sac_run / "model.zip", tmp_path / "foreign" / "model.zip", marker, keep_m2r_entry=False)
    assert main(["probe", "--encoder", str(foreign), "--data", str(edge_rollouts)]) == 2
    out = capsys.readouterr().err
    assert out.startswith("m2r probe: error: ") and "foreign/model.zip" in out and "--trust-pickle" in out
    assert len(out.strip().splitlines()) == 1
    assert not marker.exists()


def test_finetune_encoder_runs_no_pickle(sac_run, tmp_path, capsys) -> None:
    marker = tmp_path / "pwned"
    foreign = craft_zip(sac_run / "model.zip", tmp_path / "foreign" / "model.zip", marker, keep_m2r_entry=False)
    args = ["finetune", "--env", ENV, "--algo", "sac", "--mode", "frozen", "--steps", "40", "--eval-freq", "40",
            *TINY, *FAMILY["sac"]]  # fmt: skip
    assert main([*args, "--encoder", str(foreign), "--out", str(tmp_path / "refused")]) == 2
    out = capsys.readouterr().err
    assert out.startswith("m2r finetune: error: ") and "foreign/model.zip" in out and "pickle" in out
    crafted = craft_zip(sac_run / "model.zip", tmp_path / "ours" / "model.zip", marker)
    run = tmp_path / "frozen"
    assert main([*args, "--encoder", str(crafted), "--out", str(run)]) == 0
    reference = m2r.load_encoder(sac_run / "model.zip").state_dict()
    kept = m2r.load_encoder(run / "encoder.pt").state_dict()
    assert all(torch.equal(kept[k], v) for k, v in reference.items())
    assert not marker.exists()


def test_eval_and_load_policy_run_no_pickle(sac_run, tmp_path, capsys) -> None:
    from m2r.viz import policy

    marker = tmp_path / "pwned"
    for keep in (True, False):  # with m2r.json, and as m2r wrote zips before it
        run = copy_run(sac_run, tmp_path / f"run{keep}")
        craft_zip(sac_run / "model.zip", run / "model.zip", marker, keep_m2r_entry=keep)
        assert main(["eval", str(run / "model.zip"), "--episodes", "1"]) == 0
        assert "1 episodes: return" in capsys.readouterr().out
        model, env = policy.load_policy(run)
        assert model.num_timesteps == 80
        env.close()
    assert not marker.exists()
    bad = copy_run(sac_run, tmp_path / "bad")
    with zipfile.ZipFile(bad / "model.zip", "a") as zf, zf.open("stranger.pth", "w") as fh:  # not the model's
        torch.save({"w": torch.zeros(1)}, fh)
    assert main(["eval", str(bad / "model.zip"), "--episodes", "1"]) == 2
    out = capsys.readouterr().err
    assert out.startswith("m2r eval: error: ") and "bad/model.zip" in out and "stranger.pth" in out


def test_collect_policy_runs_no_pickle(sac_run, tmp_path, capsys) -> None:
    marker = tmp_path / "pwned"
    run = copy_run(sac_run, tmp_path / "run")
    craft_zip(sac_run / "model.zip", run / "model.zip", marker)
    args = ["collect", "--env", ENV, "--image-size", "64", "--episodes", "1", "--max-episode-steps", "5",
            "--no-progress", "--workers", "1"]  # fmt: skip
    assert main([*args, "--policy", str(run / "model.zip"), "--out", str(tmp_path / "ours.h5")]) == 0
    foreign = craft_zip(sac_run / "model.zip", tmp_path / "foreign" / "model.zip", marker)
    capsys.readouterr()
    assert main([*args, "--policy", str(foreign), "--out", str(tmp_path / "foreign.h5")]) == 2
    out = capsys.readouterr().err
    assert out.startswith("m2r collect: error: --policy ") and "foreign/model.zip" in out and "--trust-pickle" in out
    assert not marker.exists() and not (tmp_path / "foreign.h5").exists()


def test_resume_runs_no_pickle_and_continues(sac_run, tmp_path, capsys) -> None:
    marker = tmp_path / "pwned"
    run = copy_run(sac_run, tmp_path / "run")
    craft_zip(sac_run / "model.zip", run / "model.zip", marker)
    resume = ["finetune", "--env", ENV, "--algo", "m2curl_sac", "--steps", "120", "--out", str(run), "--resume"]
    assert main(resume) == 0
    cfg = yaml.safe_load((run / "config.yaml").read_text())
    env = make_run_env(cfg, run, 1, 0, subproc=False)
    model = load_run_checkpoint(run, cfg, env)
    assert model.num_timesteps == 120 and model.replay_buffer.pos == 120  # continued, buffer and all
    assert model._n_updates == 120 - 60  # one gradient step per env step after learning_starts 60
    env.close()
    assert not marker.exists()


def test_resume_refuses_a_crafted_replay_buffer(sac_run, tmp_path, capsys) -> None:
    marker = tmp_path / "pwned"
    resume = ["finetune", "--env", ENV, "--algo", "m2curl_sac", "--steps", "120", "--resume"]
    # an .npz with an object array: its .npy pickles, which np.load(allow_pickle=False) will not read
    run = copy_run(sac_run, tmp_path / "npz")
    with np.load(run / "replay_buffer.npz") as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["array.rewards"] = np.array([Touch(marker)], dtype=object)
    with open(run / "replay_buffer.npz", "wb") as fh:
        np.savez(fh, **arrays)
    assert main([*resume, "--out", str(run)]) == 2
    out = capsys.readouterr().err.strip().splitlines()[-1]  # after the warnings of flags a resume ignores
    assert out.startswith("m2r finetune: error: ") and "npz/replay_buffer.npz" in out
    # the pickled buffer m2r wrote before replay_buffer.npz
    run = copy_run(sac_run, tmp_path / "pkl")
    (run / "replay_buffer.npz").unlink()
    (run / "replay_buffer.pkl").write_bytes(pickle.dumps(Touch(marker)))
    assert main([*resume, "--out", str(run)]) == 2
    out = capsys.readouterr().err.strip().splitlines()[-1]  # after the warnings of flags a resume ignores
    assert "pkl/replay_buffer.pkl: a pickled replay buffer" in out and "m2r does not unpickle" in out
    assert not marker.exists()
    assert json.loads((run / "status.json").read_text())["timesteps"] == 80  # left as it was


@pytest.mark.parametrize("which", ["sac", "ppo"])
def test_safe_load_restores_what_sb3s_load_did(sac_run, ppo_run, which) -> None:
    """Every state dict, optimizer state, variable and counter SB3's unpickling load gave (on the
    file m2r just wrote itself, so trusted here) is what the tensors-only rebuild gives."""
    from m2r.rl import M2RPPO, M2RSAC

    run = sac_run if which == "sac" else ppo_run
    cfg = yaml.safe_load((run / "config.yaml").read_text())
    env = make_run_env(cfg, run, 1, 0, subproc=False)
    ours = load_model(run / "model.zip", env, cfg, device="cpu", training=True)
    theirs = (M2RSAC if which == "sac" else M2RPPO).load(run / "model.zip", env=env, device="cpu")
    names, variables = theirs._get_torch_save_params()
    assert "m2curl" in names  # heads and momentum encoders
    ours_params, theirs_params = ours.get_parameters(), theirs.get_parameters()
    assert ours_params.keys() == theirs_params.keys() == set(names)
    for name in names:
        a, b = ours_params[name], theirs_params[name]
        if "optimizer" in name:
            assert a["param_groups"] == b["param_groups"], name
            a, b = a["state"], b["state"]
            assert a.keys() == b.keys() and all(a[k].keys() == b[k].keys() for k in a), name
            a = {f"{k}.{s}": v for k, d in a.items() for s, v in d.items()}
            b = {f"{k}.{s}": v for k, d in b.items() for s, v in d.items()}
        assert a.keys() == b.keys(), name
        for key in a:
            assert torch.equal(torch.as_tensor(a[key]), torch.as_tensor(b[key])), f"{name}: {key}"
    for name in variables:
        assert torch.equal(getattr(ours, name), getattr(theirs, name)), name
    for key in ("num_timesteps", "_n_updates", "_episode_num", "augment", "aug_padding", "contrastive"):
        assert getattr(ours, key) == getattr(theirs, key), key
    assert list(ours.ep_info_buffer) == list(theirs.ep_info_buffer) and len(ours.ep_info_buffer) > 0
    assert ours.augmentation.padding == theirs.augmentation.padding
    assert ours.m2curl.encoder is next(e for e in extractors(ours) if isinstance(e, M2RExtractor)).encoder
    if which == "sac":
        load_replay_buffer(ours.replay_buffer, run / "replay_buffer.npz", ours.num_timesteps)
        assert ours.replay_buffer.pos == 80 and not ours.replay_buffer.full
        assert ours.replay_buffer.observations["visual"][:80].any()
    env.close()


def test_replay_buffer_round_trip_when_full(tmp_path) -> None:
    from gymnasium import spaces
    from stable_baselines3.common.buffers import DictReplayBuffer

    space = spaces.Dict({"visual": spaces.Box(0, 255, (3, 8, 8), np.uint8), "state": spaces.Box(-1, 1, (4,))})
    action = spaces.Box(-1, 1, (2,))
    rng = np.random.default_rng(0)
    full = DictReplayBuffer(10, space, action, device="cpu")
    for _ in range(13):  # wraps around: full, pos 3
        obs, nxt = space.sample(), space.sample()
        full.add({k: v[None] for k, v in obs.items()}, {k: v[None] for k, v in nxt.items()},
                 rng.uniform(-1, 1, (1, 2)), rng.normal(size=1), np.array([False]), [{}])  # fmt: skip
    path = save_replay_buffer(full, tmp_path / "replay_buffer.npz", 13)
    assert not list(tmp_path.glob(".*"))  # no temporary file left
    fresh = DictReplayBuffer(10, space, action, device="cpu")
    load_replay_buffer(fresh, path, 13)
    assert (fresh.pos, fresh.full) == (3, True)
    for field in ("observations", "next_observations"):
        for key in space.spaces:
            assert np.array_equal(getattr(fresh, field)[key], getattr(full, field)[key]), (field, key)
    for field in ("actions", "rewards", "dones", "timeouts"):
        assert np.array_equal(getattr(fresh, field), getattr(full, field)), field
    smaller = DictReplayBuffer(8, space, action, device="cpu")
    with pytest.raises(CheckpointError, match=r"replay_buffer\.npz: .* the run's buffer takes"):
        load_replay_buffer(smaller, path)
    with pytest.warns(UserWarning, match="saved at step 13, the model at step 20"):
        load_replay_buffer(DictReplayBuffer(10, space, action, device="cpu"), path, 20)
