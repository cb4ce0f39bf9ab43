"""m2r installed like a library: the wheel in a fresh virtual environment, run from outside the checkout.

The venv reuses the test environment's packages (``--system-site-packages``: torch is not installed twice)
but has m2r itself from the wheel alone, so presets, package data and the ``m2r`` command are what a
user of ``pip install m2r`` gets.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
# left out of the wheel's source: the checkout's own folders (at its top only: m2r/data is the package's) and
# build artefacts anywhere
TOP = ("data", "docs", "notebooks", "tests", "studies")
SKIP = (".git", "build", "dist", "*.egg-info", "__pycache__")


def _skip(folder: str, names: list[str]) -> set[str]:
    top = {n for n in names if n in TOP} if Path(folder) == REPO else set()
    return top | set(shutil.ignore_patterns(*SKIP)(folder, names))


pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def venv(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("wheel")
    src = root / "src"
    shutil.copytree(REPO, src, symlinks=True, ignore=_skip)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w",
                    str(root / "dist"), str(src)], check=True)  # fmt: skip
    wheel = next((root / "dist").glob("m2r-*.whl"))
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", str(root / "venv")],
                   check=True)  # fmt: skip
    python = root / "venv" / "bin" / "python"
    subprocess.run([str(python), "-m", "pip", "install", "-q", "--no-deps", "--no-index", "--force-reinstall",
                    str(wheel)], check=True)  # fmt: skip
    return root / "venv"


def _m2r(venv: Path, cwd: Path, *argv: str) -> str:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "M2R_DEBUG")}
    proc = subprocess.run([str(venv / "bin" / argv[0]), *argv[1:]], cwd=cwd, env=env, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(argv)} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return proc.stdout


def test_the_installed_wheel_runs_the_pipeline_from_any_directory(venv: Path, tmp_path: Path) -> None:
    where = _m2r(venv, tmp_path, "python", "-c", "import m2r, m2r.presets; print(m2r.presets.PRESETS_DIR)")
    assert Path(where.strip()).is_relative_to(venv), "m2r comes from the wheel, not the checkout"
    assert "usage: m2r" in _m2r(venv, tmp_path, "m2r", "--help")
    listing = _m2r(venv, tmp_path, "m2r", "presets")
    assert "edge_follow_sac" in listing and "default" in listing and "edge_follow_expert" in listing
    tiny = ["--threads", "1"]
    _m2r(venv, tmp_path, "m2r", "collect", "--config", "edge_follow_expert", "--episodes", "3", "--workers", "1",
         "--max-episode-steps", "30", "--out", "dataset", "--no-progress")  # fmt: skip
    _m2r(venv, tmp_path, "m2r", "pretrain", "--config", "default", "--data", "dataset", "--out", "pretrain",
         "--max-steps", "2", "--batch-size", "16", "--val-batch-size", "16", "--features-dim", "16",
         "--hidden-dim", "32", "--proj-dim", "16", "--val-every", "2", "--ckpt-every", "2", "--no-progress-bar",
         *tiny)  # fmt: skip
    _m2r(venv, tmp_path, "m2r", "finetune", "--config", "edge_follow_sac", "--algo", "sac", "--mode", "frozen",
         "--encoder", "pretrain/encoder.pt", "--steps", "300", "--eval-freq", "300", "--eval-episodes", "1",
         "--env-kwargs", '{"max_episode_steps": 50}', "--out", "runs/sac", *tiny)  # fmt: skip
    assert "score" in _m2r(venv, tmp_path, "m2r", "eval", "runs/sac/model.zip", "--episodes", "1")
    _m2r(venv, tmp_path, "m2r", "report", "runs", "--out", "report")
    assert "SAC (frozen)" in (tmp_path / "report" / "report.md").read_text()
    _m2r(venv, tmp_path, "m2r", "export", "pretrain", "--out", "encoder")
    script = """
import gymnasium as gym, m2r
from stable_baselines3 import SAC
env = gym.make("m2r/EdgeFollow-v0", obs_mode="visuotactile", image_size=64, max_episode_steps=10)
kw = dict(features_extractor_class=m2r.rl.M2RExtractor, features_extractor_kwargs=dict(encoder="encoder", freeze=True))
model = SAC("MultiInputPolicy", env, policy_kwargs=kw, buffer_size=50, learning_starts=5, batch_size=4, device="cpu")
model.learn(10)
print("features", m2r.load_encoder("encoder").features_dim, model.predict(env.reset(seed=0)[0])[0].shape)
"""
    assert "features 32 (2,)" in _m2r(venv, tmp_path, "python", "-c", script)


def test_the_installed_quickstart_finds_its_presets(venv: Path, tmp_path: Path) -> None:
    out = _m2r(venv, tmp_path, "m2r", "quickstart", "--out", "qs", "--episodes", "2", "--pretrain-steps", "2",
               "--rl-steps", "60", "--joint-steps", "40", "--eval-episodes", "1")  # fmt: skip
    assert "--config edge_follow_sac" in out and "--config default" in out
    assert "main run (SAC on the frozen pretrained encoder), 60 env steps" in out
    assert (tmp_path / "qs" / "report" / "report.md").is_file()
