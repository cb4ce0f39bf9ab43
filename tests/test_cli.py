"""The m2r command line: presets, flag overrides, effective config, render."""

from __future__ import annotations

import argparse

import numpy as np
import pytest
import yaml
from PIL import Image

from m2r.cli import main
from m2r.config import ConfigError, apply_preset, save_effective_config


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="m2r")
    sub = parser.add_subparsers(dest="command")
    p = sub.add_parser("demo")
    p.add_argument("--config")
    p.add_argument("--env", required=True)
    p.add_argument("--steps", type=int, default=10)
    p.add_argument("--mode", choices=["a", "b"], default="a")
    p.add_argument("--keys", nargs="+", choices=["x", "y"], default=["x"])
    return parser


def test_preset_sets_defaults_and_flags_override(tmp_path) -> None:
    preset = tmp_path / "p.yaml"
    preset.write_text("env: m2r/EdgeFollow-v0\nsteps: 50\nmode: b\nkeys: [x, y]\n")
    args = apply_preset(_parser(), ["demo", "--config", str(preset), "--steps", "7"])
    assert (args.env, args.steps, args.mode, args.keys) == ("m2r/EdgeFollow-v0", 7, "b", ["x", "y"])
    path = save_effective_config(args, tmp_path / "run")
    saved = {"env": "m2r/EdgeFollow-v0", "steps": 7, "mode": "b", "keys": ["x", "y"]}
    assert yaml.safe_load(path.read_text()) == saved
    # the saved config reruns the same thing
    again = apply_preset(_parser(), ["demo", "--config", str(path)])
    assert (again.env, again.steps, again.mode, again.keys) == ("m2r/EdgeFollow-v0", 7, "b", ["x", "y"])


@pytest.mark.parametrize(
    "text, match",
    [
        ("stepz: 3\n", "unknown option\\(s\\) stepz"),
        ("- 1\n- 2\n", "must be a mapping"),
        ("mode: c\n", "not one of"),
        ("keys: [x, z]\n", "'z' is not one of"),
    ],
)
def test_bad_preset_is_a_clear_error(tmp_path, text, match) -> None:
    preset = tmp_path / "bad.yaml"
    preset.write_text(text)
    with pytest.raises(ConfigError, match=match) as err:
        apply_preset(_parser(), ["demo", "--env", "x", "--config", str(preset)])
    assert str(preset) in str(err.value)


def test_missing_preset_file(tmp_path) -> None:
    with pytest.raises(SystemExit):
        main(["render", "--config", str(tmp_path / "nope.yaml"), "--env", "x", "--out", "y"])


def test_render_writes_a_picture(tmp_path) -> None:
    out, gif = tmp_path / "view.png", tmp_path / "view.gif"
    assert main(["render", "--env", "m2r/EdgeFollow-v0", "--out", str(out), "--gif", str(gif),
                 "--image-size", "64", "--max-steps", "12", "--frames", "3"]) == 0  # fmt: skip
    sheet = np.asarray(Image.open(out))
    assert sheet.shape == (3 * 192, 2 * 192, 3)
    visual, tactile = sheet[:, :192], sheet[:, 192:]
    assert visual.std() > 10  # a real scene, not a blank
    assert tactile.max() > 0  # the sensor starts pressed onto the edge
    assert Image.open(gif).n_frames == 13


def test_building_the_parsers_imports_no_torch_pybullet_h5py_or_sb3() -> None:
    import subprocess
    import sys

    code = (
        "import sys, m2r.cli\n"
        "m2r.cli.build_parser()\n"
        "heavy = [m for m in ('torch', 'pybullet', 'h5py', 'stable_baselines3', 'lightning') if m in sys.modules]\n"
        "print(heavy)\n"
    )
    assert (
        subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip() == "[]"
    )
