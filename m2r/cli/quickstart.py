"""``m2r quickstart``: the whole pipeline on one task at tiny scale (minutes on a laptop CPU).

collect (expert rollouts → HDF5) → pretrain (M2CURL, Lightning) → finetune (SAC with the pretrained
encoder frozen, and M2CURL-SAC trained jointly from scratch) → report (table + learning curves).
Each stage runs the real ``m2r`` command; rerunning continues where a stage stopped.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

PRESET = Path(__file__).resolve().parents[2] / "pretrain" / "default.yaml"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--env", default="m2r/EdgeFollow-v0")
    parser.add_argument("--out", type=Path, default=Path("data/quickstart"))
    parser.add_argument("--episodes", type=int, default=12, help="expert episodes to collect")
    parser.add_argument("--pretrain-steps", type=int, default=200)
    parser.add_argument("--rl-steps", type=int, default=1600, help="env steps per finetune run")
    parser.add_argument("--seed", type=int, default=0)


def run(args: argparse.Namespace) -> int:
    from m2r.cli import main

    out: Path = args.out
    data, pretrain, runs, report = out / "dataset", out / "pretrain", out / "runs", out / "report"
    rl = ["--env", args.env, "--image-size", "64", "--steps", str(args.rl_steps), "--seed", str(args.seed),
          "--eval-freq", str(args.rl_steps // 4), "--eval-episodes", "3", "--runs-dir", str(runs),
          "--learning-starts", "400", "--buffer-size", "5000", "--batch-size", "32", "--train-freq", "4",
          "--net-arch", "64 64", "--hidden-dim", "256"]  # fmt: skip
    preset = ["--config", str(PRESET)] if PRESET.exists() else []  # absent outside a source checkout
    stages = [
        ("collect", ["collect", "--env", args.env, "--policy", "expert", "--episodes", str(args.episodes),
                     "--workers", "2", "--image-size", "64", "--seed", str(args.seed), "--out", str(data),
                     *(["--resume"] if data.exists() else [])]),
        ("pretrain", ["pretrain", *preset, "--data", str(data), "--out", str(pretrain),
                      "--max-steps", str(args.pretrain_steps), "--batch-size", "64", "--features-dim", "64",
                      "--hidden-dim", "256", "--val-every", str(args.pretrain_steps), "--ckpt-every",
                      str(args.pretrain_steps), "--seed", str(args.seed)]),
        ("finetune: SAC, frozen pretrained encoder",
         ["finetune", "--algo", "sac", "--mode", "frozen", "--encoder", str(pretrain / "encoder.pt"), *rl]),
        ("finetune: M2CURL-SAC, joint", ["finetune", "--algo", "m2curl_sac", "--features-dim", "64", *rl]),
        ("report", ["report", str(runs), "--out", str(report), "--milestones",
                    str(args.rl_steps // 2), str(args.rl_steps)]),
    ]  # fmt: skip
    start = time.time()
    for name, argv in stages:
        state = _state(name, out, args)
        if state == "done":
            print(f"== {name}: done already, skipped")
            continue
        if state == "interrupted":
            argv = [*argv, "--resume"]
        elif state == "restart":  # stopped before its first checkpoint: nothing to keep
            argv = [*argv, "--overwrite"]
        print(f"== {name}: m2r {' '.join(argv)}", flush=True)
        code = main(argv)
        if code:
            print(f"m2r quickstart: stage '{name}' failed (exit {code}); fix it and rerun to continue")
            return code
    print(f"\nquickstart finished in {(time.time() - start) / 60:.1f} min")
    print(f"table:  {report / 'report.md'}\nplots:  {', '.join(str(p) for p in sorted(report.glob('*.png')))}")
    return 0


def _state(stage: str, out: Path, args: argparse.Namespace) -> str:
    """``done``, ``interrupted`` (a run to resume), ``restart`` (pretraining stopped before a checkpoint), ``todo``."""
    import json

    if stage == "pretrain":
        run = out / "pretrain"
        if (run / "encoder.pt").exists():
            return "done"
        if (run / "checkpoints" / "last.ckpt").exists():
            return "interrupted"
        return "restart" if run.is_dir() and any(run.iterdir()) else "todo"
    if stage.startswith("finetune"):
        algo = "sac__frozen" if "frozen" in stage else "m2curl_sac__joint"
        task = args.env.replace("/", "-").replace(":", "-")
        run = out / "runs" / f"{task}__{algo}__visuotactile__s{args.seed}"
        status = run / "status.json"
        if status.exists() and json.loads(status.read_text())["state"] == "done":
            return "done"
        return "interrupted" if (run / "model.zip").exists() else "todo"
    return "todo"
