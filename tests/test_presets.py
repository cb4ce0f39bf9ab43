"""Shipped presets: found by name from any working directory, listed and shown by `m2r presets`."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from m2r.cli import main
from m2r.config import ConfigError, resolve_preset
from m2r.presets import PRESETS_DIR, shipped_presets

REPO = Path(__file__).resolve().parents[1]


def test_every_stage_folder_ships_its_presets_and_the_checkout_links_to_the_same_files() -> None:
    names = {(p.stage, p.name) for p in shipped_presets()}
    assert ("rl", "edge_follow_sac") in names and ("pretrain", "default") in names
    assert ("collect", "object_push_expert") in names
    assert len(names) == len({n for _, n in names}), "preset names are unique across stages"
    for stage in ("collect", "pretrain", "rl"):  # one copy: the checkout's stage folders are the package's
        assert (REPO / stage).resolve() == (PRESETS_DIR / stage).resolve()
    for preset in shipped_presets():
        assert preset.description, f"{preset.path} starts with a one-line description comment"
        assert isinstance(yaml.safe_load(preset.path.read_text()), dict)


@pytest.mark.parametrize("value", ["edge_follow_sac", "edge_follow_sac.yaml", "rl/edge_follow_sac.yaml"])
def test_a_preset_is_found_by_name_from_any_directory(value: str, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert resolve_preset(value, "finetune") == PRESETS_DIR / "rl" / "edge_follow_sac.yaml"


def test_a_path_wins_over_a_shipped_name_and_never_falls_back(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "default").write_text("max_steps: 3\n")
    assert resolve_preset("default", "pretrain") == Path("default")
    with pytest.raises(ConfigError, match=r"preset mine/default\.yaml does not exist"):
        resolve_preset("mine/default.yaml", "pretrain")  # a path to a missing file is not the shipped one


def test_an_unknown_name_lists_the_close_matches(capsys, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as stop:
        main(["finetune", "--config", "edge_folow_sac"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "preset edge_folow_sac does not exist" in err and "close matches: edge_follow_sac" in err


def test_m2r_presets_lists_and_shows(capsys) -> None:
    assert main(["presets"]) == 0
    out = capsys.readouterr().out
    for preset in shipped_presets():
        assert preset.name in out
    assert "m2r finetune" in out and "m2r collect" in out
    assert main(["presets", "show", "object_push_sac"]) == 0
    shown = capsys.readouterr().out
    assert shown == (PRESETS_DIR / "rl" / "object_push_sac.yaml").read_text()
    assert yaml.safe_load(shown)["env"] == "m2r/ObjectPush-v0"


def test_finetune_with_a_shipped_preset_by_name_outside_the_checkout(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    argv = ["finetune", "--config", "edge_follow_sac", "--algo", "sac", "--obs-mode", "state", "--steps", "40",
            "--eval-freq", "40", "--eval-episodes", "1", "--learning-starts", "20", "--batch-size", "8",
            "--env-kwargs", '{"max_episode_steps": 20}', "--out", "run", "--threads", "1"]  # fmt: skip
    assert main(argv) == 0
    cfg = yaml.safe_load((tmp_path / "run" / "config.yaml").read_text())
    assert cfg["gamma"] == 0.95 and cfg["reward_scale"] == 10.0 and cfg["env"] == "m2r/EdgeFollow-v0"
