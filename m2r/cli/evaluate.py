"""``m2r eval MODEL``: return statistics of a trained model, its episodes as a CSV, and a GIF of its visual and
tactile streams."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from m2r.checks import POSITIVE_INT, SEED
from m2r.cli.flags import add_settings_flags
from m2r.errors import InputError
from m2r.run_folder import FRESH_SEED
from m2r.settings import StageSettings, option


@dataclass(kw_only=True)
class EvalSettings(StageSettings):
    """Everything ``m2r eval`` takes (see its ``--help``)."""

    STAGE = "eval"

    model: Path = option(positional=True, help="model.zip of an `m2r finetune` run (its config.yaml beside it)")
    episodes: int = option(10, type=POSITIVE_INT)
    seed: int = option(FRESH_SEED, type=SEED)
    gif: Path | None = option(None, help="write the first episode's visual | tactile streams as a GIF")
    csv: Path | None = option(None, help="write one row per episode (the columns of eval_episodes.csv)")
    overwrite: bool = option(False, action="store_true", help="replace an existing --csv file")
    device: str = option("auto")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per field of :class:`EvalSettings`."""
    add_settings_flags(parser, EvalSettings)


def outputs(args: argparse.Namespace) -> list[Path]:
    return [args.gif, args.csv]


def _check_csv(args: argparse.Namespace) -> None:
    """Say before any episode is played that --csv would replace a file or names a folder."""
    if args.csv is None:
        return
    if args.csv.is_dir():
        raise InputError(f"--csv {args.csv} is a folder; expected a file name such as episodes.csv")
    if args.csv.exists() and not args.overwrite:
        raise InputError(f"--csv {args.csv} exists; pass --overwrite to replace it")


def run(args: argparse.Namespace) -> int:
    from m2r.rl.evaluation import evaluate_saved
    from m2r.run_folder import CONFIG_FILE, read_config
    from m2r.scores import format_score

    args = EvalSettings.from_args(args)  # the command's settings, by the names of its flags
    cfg_path = args.model.parent / CONFIG_FILE
    if not args.model.is_file() or not cfg_path.is_file():
        raise InputError(f"{args.model}: expected the model.zip of an m2r finetune run, with {CONFIG_FILE} beside it")
    _check_csv(args)
    cfg = read_config(args.model.parent)
    # rebuilt from its config.yaml, tensors only: no pickle
    result, model = evaluate_saved(args.model, args.episodes, args.seed, args.device, args.csv)
    r = np.asarray(result["returns"])
    print(
        f"{cfg['env']} {cfg['algo']} ({cfg['mode']}), {args.episodes} episodes: "
        f"return {r.mean():.2f} ± {r.std():.2f} (min {r.min():.2f}, max {r.max():.2f}), "
        f"score {format_score(result['score'])}, length {result['mean_length']:.1f}, "
        f"success {100 * result['success_rate']:.0f}%"
    )
    if args.csv:
        print(f"episodes -> {args.csv}")
    if args.gif:
        _write_gif(model, cfg, args)
        print(f"GIF -> {args.gif}")
    return 0


def _write_gif(model, cfg, args) -> None:
    """One deterministic episode with both image streams rendered (whatever the policy observes)."""
    from m2r.envs.viz import write_gif
    from m2r.rl.build import make_run_env
    from m2r.viz.policy import task_of

    env = make_run_env(cfg, args.model.parent, 1, args.seed, subproc=False, training=False)
    task = task_of(env)
    obs, frames, done = env.reset(), [], False
    while not done:
        frames.append({"visual": task.camera.image(), "tactile": task.tactile_image()})
        obs, _, dones, _ = env.step(model.predict(obs, deterministic=True)[0])
        done = bool(dones[0])
    write_gif(frames, args.gif)
    env.close()
