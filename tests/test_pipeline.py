"""The whole pipeline through its real entry points, at tiny budgets; and the shipped presets."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from m2r.cli import build_parser, main
from m2r.config import apply_preset, effective_config
from m2r.rl.algorithms import ALGORITHMS, FAMILIES
from m2r.rl.build import resolve_mode
from m2r.rl.settings import FinetuneSettings

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("preset", sorted((ROOT / "rl").glob("*.yaml")), ids=lambda p: p.name)
def test_rl_presets_parse_for_every_algorithm_of_their_family(preset: Path) -> None:
    fam = preset.stem.rsplit("_", 1)[1]  # rl/<task>_<family>.yaml
    assert fam in FAMILIES
    for algo in [name for name, a in ALGORITHMS.items() if a.family == fam]:
        args = apply_preset(build_parser(), ["finetune", "--config", str(preset), "--algo", algo])
        cfg = effective_config(args)
        assert resolve_mode(cfg) == ("joint" if ALGORITHMS[algo].contrastive else "scratch")
        preset_values = yaml.safe_load(preset.read_text())
        for key, value in preset_values.items():  # every preset key is a flag, and reaches the run's config
            assert cfg[key] == value, key
        m2curl = FinetuneSettings.from_config(cfg).m2curl()  # the run's β and temperature: preset, else family's
        assert (m2curl.beta, m2curl.temperature) == ((0.1, 0.1) if fam == "sac" else (1.0, 0.05))
        if fam == "sac":  # the settings the tuning found (docs/rl-tuning.md), shared by the whole family
            assert cfg["shape_reward"] and cfg["normalize_obs"] and cfg["reward_scale"] == 10.0


def test_quickstart_end_to_end(tmp_path: Path, capsys) -> None:
    out = tmp_path / "qs"
    argv = ["quickstart", "--out", str(out), "--episodes", "2", "--pretrain-steps", "4", "--rl-steps", "480",
            "--joint-steps", "240", "--eval-episodes", "1"]  # fmt: skip
    assert main(argv) == 0
    assert "main run (SAC on the frozen pretrained encoder), 480 env steps" in capsys.readouterr().out
    cfg = yaml.safe_load(
        (out / "runs" / "m2r-EdgeFollow-v0__sac__frozen__visuotactile__s0" / "config.yaml").read_text()
    )
    assert cfg["shape_reward"] and cfg["gamma"] == 0.95  # the task's preset
    assert (out / "pretrain" / "encoder.pt").exists()
    report = (out / "report" / "report.md").read_text()
    assert "M2CURL-SAC (joint)" in report and "SAC (frozen)" in report
    assert list((out / "report").glob("*.png"))
    # a second run finds every stage done
    assert main(argv) == 0
    assert capsys.readouterr().out.count("done already, skipped") == 3
