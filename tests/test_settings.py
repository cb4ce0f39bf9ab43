"""The settings objects and the algorithm registry: the CLI, files and Python calls agree on them."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from m2r.cli import build_parser
from m2r.config import apply_preset, effective_config
from m2r.errors import InputError
from m2r.pretrain.settings import PretrainSettings
from m2r.rl.algorithms import ALGORITHMS, FAMILIES, algorithm, find
from m2r.rl.settings import FinetuneSettings
from m2r.settings import LAMBDA_KEYS, TERMS, M2CURLSettings, upgrade_keys

ROOT = Path(__file__).resolve().parents[1]
ENV = "m2r/EdgeFollow-v0"
COMMITTED_RUNS = sorted((ROOT / "studies").glob("*/runs/*/*/config.yaml"))


def _subparser(command: str):
    return next(a for a in build_parser()._actions if a.dest == "command").choices[command]


def _parse(*argv: str) -> dict:
    return effective_config(apply_preset(build_parser(), list(argv)))


# --- the registry ------------------------------------------------------------------------------------------------
def test_every_cli_algo_is_in_the_registry_and_back() -> None:
    from m2r.bench.rl import CONFIGS
    from m2r.report.methods import ALGOS as REPORTED

    assert set(next(a for a in _subparser("finetune")._actions if a.dest == "algo").choices) == set(ALGORITHMS)
    assert set(REPORTED) == set(ALGORITHMS)
    assert {a for a, _ in CONFIGS} == set(ALGORITHMS)
    assert len({a.display for a in ALGORITHMS.values()}) == len(ALGORITHMS)
    for name, algo in ALGORITHMS.items():
        assert algo.name == name and algo.family in FAMILIES
        assert find(algo.family, algo.augment, algo.contrastive) is algo
        assert algo.default_mode() in algo.modes


def test_registry_classes_and_family_defaults() -> None:
    from stable_baselines3 import PPO, SAC

    from m2r.rl import M2RPPO, M2RSAC

    assert algorithm("m2curl_sac").cls is M2RSAC and issubclass(M2RSAC, SAC)
    assert algorithm("rad_ppo").cls is M2RPPO and issubclass(M2RPPO, PPO)
    from m2r.rl.features import FeaturesPPOPolicy, FeaturesSACPolicy

    # a frozen run with cached features acts through its family's features policy (m2r.load_policy)
    assert (FAMILIES["sac"].features_policy, FAMILIES["ppo"].features_policy) == (FeaturesSACPolicy, FeaturesPPOPolicy)
    # the paper's β and temperature per family (docs/DESIGN): SAC 0.1, 0.1; PPO 1, 0.05
    assert (FAMILIES["sac"].beta, FAMILIES["sac"].temperature) == (0.1, 0.1)
    assert (FAMILIES["ppo"].beta, FAMILIES["ppo"].temperature) == (1.0, 0.05)
    ppo = FinetuneSettings(env=ENV, algo="m2curl_ppo").m2curl()
    assert (ppo.beta, ppo.temperature) == (1.0, 0.05)
    with pytest.raises(ValueError, match="unknown algo 'td3'"):
        algorithm("td3")


# --- M2CURL settings ---------------------------------------------------------------------------------------------
def test_m2curl_settings_flat_round_trip() -> None:
    settings = M2CURLSettings(lambdas={"vv": 1, "tt": 0.5, "vt": 0, "tv": 2}, temperature=0.05, beta=1, proj_dim=16)
    flat = settings.flat()
    assert [flat[k] for k in LAMBDA_KEYS] == [1.0, 0.5, 0.0, 2.0] and list(settings.lambdas) == list(TERMS)
    assert M2CURLSettings.from_flat(flat, strict=True) == settings
    assert M2CURLSettings.from_flat({"lambda_vt": 0}).lambdas == {"vv": 1.0, "tt": 1.0, "vt": 0.0, "tv": 1.0}
    with pytest.raises(InputError, match="unknown M2CURL setting"):
        M2CURLSettings.from_flat({"lambda_xy": 1.0}, strict=True)


# --- the CLI's defaults are the settings' -------------------------------------------------------------------------
def test_finetune_flags_default_to_the_settings() -> None:
    cfg = _parse("finetune", "--env", ENV, "--algo", "sac")
    assert cfg == FinetuneSettings(env=ENV, algo="sac").config()


def test_pretrain_flags_default_to_the_settings() -> None:
    cfg = _parse("pretrain", "--data", "d.h5", "--out", "o")
    assert cfg == PretrainSettings(data="d.h5", out="o").config()  # one dataset stays a path in config.yaml


# --- old files: config.yaml, presets ----------------------------------------------------------------------------
@pytest.mark.parametrize("path", COMMITTED_RUNS, ids=lambda p: p.parent.name)
def test_committed_run_configs_load_as_settings(path: Path) -> None:
    saved = yaml.safe_load(path.read_text())
    # written before the rename (aug_padding) or after it (shift_padding), never both
    prefix = "aug" if "aug_padding" in saved else "shift"
    assert ("aug_padding" in saved) != ("shift_padding" in saved)
    settings = FinetuneSettings.from_config(saved)
    assert (settings.shift_padding, settings.tactile_shift_padding) == (saved[f"{prefix}_padding"],
                                                                        saved[f"tactile_{prefix}_padding"])  # fmt: skip
    m2curl = settings.m2curl()
    assert [m2curl.lambdas[t] for t in TERMS] == [saved[k] for k in LAMBDA_KEYS]
    assert (m2curl.beta, m2curl.temperature, m2curl.momentum) == (
        saved["beta"],
        saved["temperature"],
        saved["momentum"],
    )
    assert FinetuneSettings.from_config(settings.config()) == settings  # config.yaml <-> settings
    config = settings.config()
    assert {k: config[k] for k in upgrade_keys(saved)} == upgrade_keys(saved)  # every saved value kept


def test_committed_runs_exist() -> None:
    assert len(COMMITTED_RUNS) >= 20


def test_settings_refuse_unknown_and_missing_options() -> None:
    with pytest.raises(InputError, match=r"unknown finetune option.*stepz"):
        FinetuneSettings.from_config({"env": ENV, "algo": "sac", "stepz": 10})
    with pytest.raises(InputError, match=r"option\(s\) stepz \(remove them, or rename them to today's options\)"):
        FinetuneSettings.from_config({"env": ENV, "algo": "sac", "stepz": 10})  # an old file: says how to convert it
    with pytest.raises(InputError, match=r"needs option.*algo"):
        FinetuneSettings.from_config({"env": ENV})
    with pytest.raises(InputError, match=r"needs option.*out"):
        PretrainSettings.from_config({"data": "d.h5"})


# --- one name for the shift ----------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("command", "old", "required"),
    [("finetune", "aug", ["--env", ENV, "--algo", "rad_sac"]), ("pretrain", "crop", ["--data", "d", "--out", "o"])],
)
def test_old_shift_flags_and_keys_still_work(tmp_path, capsys, command, old, required) -> None:
    new = _parse(command, *required, "--shift-padding", "3", "--tactile-shift-padding", "2")
    aliased = _parse(command, *required, f"--{old}-padding", "3", f"--tactile-{old}-padding", "2")
    assert (new["shift_padding"], new["tactile_shift_padding"]) == (3, 2) and aliased == new
    assert f"--{old}-padding is now called --shift-padding" in capsys.readouterr().err
    assert f"{old}_padding" not in aliased
    preset = tmp_path / "old.yaml"
    preset.write_text(f"{old}_padding: 3\ntactile_{old}_padding: 2\n")  # a preset or config.yaml of before
    assert _parse(command, *required, "--config", str(preset)) == new
    helptext = _subparser(command).format_help()
    assert "--shift-padding" in helptext and f"--{old}-padding" not in helptext


def test_each_stage_keeps_its_shift_default() -> None:
    assert FinetuneSettings(env=ENV, algo="rad_sac").shift_padding == 4
    assert PretrainSettings(data="d", out="o").shift_padding is None  # image size / 16


def test_old_config_rebuilds_its_model() -> None:
    """A config.yaml with the old key names (and without options added since) builds the run's model."""
    from m2r.rl.build import build_model, make_run_env

    cfg = FinetuneSettings(env=ENV, algo="m2curl_ppo", features_dim=16, proj_dim=8, hidden_dim=16, n_steps=8,
                           batch_size=8, lambda_tv=0.0, shift_padding=3, tactile_shift_padding=2).config()  # fmt: skip
    old = {k: v for k, v in cfg.items() if k not in ("shift_padding", "tactile_shift_padding", "stop_at_score")}
    old |= {"aug_padding": 3, "tactile_aug_padding": 2}
    venv = make_run_env(old, Path("unused"), 1, 0, subproc=False)
    try:
        model = build_model(old, venv)
    finally:
        venv.close()
    assert model.augmentation.padding == {"visual": 3, "tactile": 2}
    assert model.m2curl.settings == FinetuneSettings.from_config(cfg).m2curl()
    assert model.m2curl.active_terms == ("vv", "tt", "vt") and model.m2curl_settings.beta == 1.0


# --- Python entry points --------------------------------------------------------------------------------------------
def test_finetune_from_python_with_keyword_arguments(tmp_path) -> None:
    from m2r.rl.train import finetune

    options = {"obs_mode": "state", "steps": 32, "n_steps": 16, "batch_size": 16, "n_epochs": 1, "eval_freq": 32,
               "eval_episodes": 1, "env_kwargs": {"max_episode_steps": 20}, "runs_dir": str(tmp_path)}  # fmt: skip
    run = finetune(env=ENV, algo="ppo", **options)  # every other option: its default
    saved = yaml.safe_load((run / "config.yaml").read_text())
    expected = FinetuneSettings(env=ENV, algo="ppo", mode="scratch", beta=1.0, temperature=0.05, **options).config()
    assert saved == {k: v for k, v in expected.items() if k not in ("resume", "overwrite")}
    assert (run / "model.zip").is_file() and (run / "eval.csv").read_text().splitlines()[-1].startswith("32.0,")


def test_settings_fields_have_no_mutable_shared_defaults() -> None:
    a, b = FinetuneSettings(env=ENV, algo="sac"), FinetuneSettings(env=ENV, algo="sac")
    a.net_arch.append(1)
    assert b.net_arch == [256, 256] and dataclasses.replace(a).net_arch == [256, 256, 1]


def test_pretrain_from_python_with_keyword_arguments(tmp_path, edge_rollouts) -> None:
    import torch

    from m2r.pretrain import pretrain

    options = {"features_dim": 16, "hidden_dim": 32, "proj_dim": 16, "batch_size": 16, "val_batch_size": 16,
               "max_steps": 2, "val_every": 2, "ckpt_every": 2, "log_every_n_steps": 1, "progress_bar": False,
               "lambda_tv": 0.0}  # fmt: skip
    out = pretrain(data=edge_rollouts, out=tmp_path / "run", **options)  # paths or text; other options: defaults
    saved = yaml.safe_load((out / "config.yaml").read_text())
    expected = PretrainSettings(data=str(edge_rollouts), out=str(out), **options).config()
    expected |= {"shift_padding": 4, "tactile_shift_padding": 1}  # resolved from the 64 px images
    assert saved == {k: v for k, v in expected.items() if k not in ("resume", "overwrite")}
    hparams = torch.load(out / "checkpoints" / "last.ckpt", weights_only=True)["hyper_parameters"]
    assert M2CURLSettings.from_flat(hparams) == PretrainSettings(data="d", out="o", **options).m2curl()
    assert (out / "encoder.pt").is_file()


# --- a new setting is one field ----------------------------------------------------------------------------------
def _with_new_field(monkeypatch, cls: type, **kwargs) -> type:
    """``cls`` with one more field, ``extra_knob`` (default 3), wherever m2r names ``cls``."""
    import sys

    from m2r.settings import option

    kwargs.setdefault("frozen", cls.__dataclass_params__.frozen)  # a frozen dataclass's subclass is frozen too
    extended = dataclasses.make_dataclass(
        cls.__name__, [("extra_knob", int, option(3, help="a setting added as one field"))], bases=(cls,), **kwargs
    )
    for module in list(sys.modules.values()):
        if getattr(module, "__name__", "").startswith("m2r") and getattr(module, cls.__name__, None) is cls:
            monkeypatch.setattr(module, cls.__name__, extended)
    return extended


def test_a_new_finetune_setting_is_a_flag_a_preset_key_and_in_config_yaml(tmp_path, monkeypatch) -> None:
    from m2r.cli import main

    _with_new_field(monkeypatch, FinetuneSettings)
    helptext = " ".join(_subparser("finetune").format_help().split())
    assert "--extra-knob EXTRA_KNOB a setting added as one field" in helptext
    preset = tmp_path / "preset.yaml"
    preset.write_text("extra_knob: 7\nobs_mode: state\n")
    assert _parse("finetune", "--config", str(preset), "--env", ENV, "--algo", "ppo")["extra_knob"] == 7
    assert _parse("finetune", "--env", ENV, "--algo", "ppo")["extra_knob"] == 3
    argv = ["finetune", "--config", str(preset), "--env", ENV, "--algo", "ppo", "--extra-knob", "5", "--steps", "32",
            "--n-steps", "16", "--batch-size", "16", "--n-epochs", "1", "--eval-freq", "32", "--eval-episodes", "1",
            "--env-kwargs", '{"max_episode_steps": 20}', "--out", str(tmp_path / "run"), "--threads", "1"]  # fmt: skip
    assert main(argv) == 0
    saved = yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())
    assert saved["extra_knob"] == 5 and saved["obs_mode"] == "state"


def test_a_new_collect_setting_is_a_flag_a_preset_key_and_in_the_dataset_config(tmp_path, monkeypatch) -> None:
    from data_helpers import TOY

    from m2r.cli import main
    from m2r.data.settings import CollectSettings

    _with_new_field(monkeypatch, CollectSettings, frozen=True)
    assert "--extra-knob EXTRA_KNOB" in _subparser("collect").format_help()
    preset = tmp_path / "preset.yaml"
    preset.write_text(f"env: {TOY}\nextra_knob: 7\npolicy: random\nepisodes: 1\n")
    assert main(["collect", "--config", str(preset), "--out", str(tmp_path / "d.h5"), "--no-progress"]) == 0
    assert yaml.safe_load((tmp_path / "d.config.yaml").read_text())["extra_knob"] == 7


def test_a_new_pretrain_setting_is_a_flag_and_a_preset_key(tmp_path, monkeypatch) -> None:
    extended = _with_new_field(monkeypatch, PretrainSettings)
    preset = tmp_path / "preset.yaml"
    preset.write_text("extra_knob: 9\n")
    cfg = _parse("pretrain", "--config", str(preset), "--data", "d.h5", "--out", "o")
    assert cfg["extra_knob"] == 9 and extended.from_config(cfg).saved()["extra_knob"] == 9


def test_settings_name_every_bad_field_with_what_was_expected() -> None:
    bad = FinetuneSettings(env=ENV, algo="sac", steps=0, gamma=2.0, obs_mode="smell")
    with pytest.raises(InputError) as err:
        bad.validate()
    assert str(err.value) == (
        "--obs-mode: expected one of visuotactile, visual, tactile, state, visuotactile_and_feature, "
        "visual_and_feature, tactile_and_feature, got 'smell'; --steps: expected a whole number >= 1, got 0; "
        "--gamma: expected a number in [0, 1], got 2.0"
    )
    assert FinetuneSettings(env=ENV, algo="sac").validate().steps == 100_000


def test_flags_follow_the_field_types() -> None:
    """int / float / text flags parse as their field's type; bool is --x/--no-x; a list takes several values."""
    from m2r.data.settings import CollectSettings

    cfg = _parse("pretrain", "--data", "d", "--out", "o", "--no-cache", "--modalities", "tactile", "--lr", "0.5")
    assert cfg["cache"] is False and cfg["modalities"] == ["tactile"] and cfg["lr"] == 0.5
    cfg = _parse("finetune", "--env", ENV, "--algo", "sac", "--no-subproc", "--steps", "7", "--net-arch", "8 8")
    assert cfg["subproc"] is False and cfg["steps"] == 7 and cfg["net_arch"] == [8, 8]
    assert {f.name for f in dataclasses.fields(CollectSettings)} == set(_parse("collect", "--env", ENV, "--out", "o"))
