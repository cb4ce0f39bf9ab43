"""``m2r quickstart``: the whole pipeline on one task at tiny scale (minutes on a laptop CPU).

collect (expert rollouts → HDF5) → pretrain (M2CURL, Lightning, the shipped preset ``default``) →
finetune (the main run: SAC on the pretrained encoder, frozen, with the task's shipped preset
``<task>_sac``; beside it, on the second core, a short M2CURL-SAC run trained jointly from scratch) →
report (table + learning curves). Each stage runs the real ``m2r`` command; rerunning continues where a
stage stopped. It ends by printing the main run's score.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from m2r.checks import POSITIVE_INT, SEED
from m2r.cli.flags import add_settings_flags
from m2r.settings import StageSettings, option

MAIN_RUN = ("sac", "frozen")  # (algo, mode) of the main run: SAC on the frozen pretrained encoder
JOINT_RUN = ("m2curl_sac", "joint")  # and of the short demonstration of online M2CURL


def rl_preset(env_id: str) -> str:
    """The name of a task's shipped SAC preset: ``m2r/EdgeFollow-v0`` → ``edge_follow_sac``."""
    import re

    name = env_id.rsplit("/", 1)[-1].split(":")[-1].split("-v")[0]
    return f"{re.sub(r'(?<!^)(?=[A-Z])', '_', name).lower()}_sac"


@dataclass(kw_only=True)
class QuickstartSettings(StageSettings):
    """Everything ``m2r quickstart`` takes (see its ``--help``)."""

    STAGE = "quickstart"

    env: str = option("m2r/EdgeFollow-v0")
    out: Path = option(Path("data/quickstart"))
    episodes: int = option(12, type=POSITIVE_INT, help="expert episodes to collect")
    pretrain_steps: int = option(200, type=POSITIVE_INT)
    rl_steps: int = option(15_000, type=POSITIVE_INT, help="env steps of the main run (SAC, frozen)")
    eval_episodes: int = option(5, type=POSITIVE_INT, help="episodes per evaluation")
    joint_steps: int = option(1600, type=POSITIVE_INT, help="env steps of the short M2CURL-SAC run")
    seed: int = option(0, type=SEED)
    rl_config: str | None = option(None, help="preset of both RL runs (default: the task's shipped <task>_sac)")
    pretrain_config: str = option("default", help="preset of the pretraining stage")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per field of :class:`QuickstartSettings`."""
    add_settings_flags(parser, QuickstartSettings)


def run(args: argparse.Namespace) -> int:
    from m2r.config import resolve_preset

    args = QuickstartSettings.from_args(args)  # the command's settings, by the names of its flags
    out: Path = args.out
    data, pretrain, runs, report = out / "dataset", out / "pretrain", out / "runs", out / "report"
    rl_cfg, pretrain_cfg = args.rl_config or rl_preset(args.env), args.pretrain_config
    resolve_preset(rl_cfg, "finetune"), resolve_preset(pretrain_cfg, "pretrain")  # a missing preset: an error, up front
    preset = ["--config", pretrain_cfg]
    common = ["--env", args.env, "--image-size", "64", "--seed", str(args.seed), "--runs-dir", str(runs),
              "--eval-episodes", str(args.eval_episodes), "--config", rl_cfg, "--threads", "1"]  # fmt: skip
    main_run = [*common, "--steps", str(args.rl_steps), "--eval-freq", str(max(1, args.rl_steps // 5))]
    # the joint run is a short demonstration of online M2CURL at a tenth of the update cost (batch 32, one
    # update per 4 steps, small heads): at the preset's settings it would need ~0.25 s per update here
    joint_run = [*common, "--steps", str(args.joint_steps), "--eval-freq", str(max(1, args.joint_steps // 4)),
                 "--features-dim", "64", "--learning-starts", "400", "--buffer-size", "5000", "--batch-size", "32",
                 "--train-freq", "4", "--net-arch", "64 64", "--hidden-dim", "256"]  # fmt: skip
    stages = [
        ("collect", ["collect", "--env", args.env, "--policy", "expert", "--episodes", str(args.episodes),
                     "--workers", "2", "--image-size", "64", "--seed", str(args.seed), "--out", str(data),
                     *(["--resume"] if data.exists() else [])]),
        ("pretrain", ["pretrain", *preset, "--data", str(data), "--out", str(pretrain),
                      "--max-steps", str(args.pretrain_steps), "--batch-size", "64", "--features-dim", "64",
                      "--hidden-dim", "256", "--val-every", str(args.pretrain_steps), "--ckpt-every",
                      str(args.pretrain_steps), "--seed", str(args.seed)]),
        # the two RL runs side by side, one core each: the joint run in a second process, logged to a file
        (("finetune: SAC, frozen pretrained encoder",
          ["finetune", "--algo", MAIN_RUN[0], "--mode", MAIN_RUN[1], "--encoder", str(pretrain / "encoder.pt"),
           *main_run]),
         ("finetune: M2CURL-SAC, joint", ["finetune", "--algo", JOINT_RUN[0], *joint_run])),
        ("report", ["report", str(runs), "--out", str(report), "--milestones",
                    *sorted({str(args.joint_steps), str(args.rl_steps)}, key=int)]),
    ]  # fmt: skip
    start = time.time()
    for step in stages:
        foreground, *background = step if isinstance(step[0], tuple) else (step,)
        side = [_start(name, argv, out, args) for name, argv in background]
        code = _run_stage(*foreground, out, args)
        for name, proc in (s for s in side if s[1] is not None):
            if proc.wait():
                print(f"m2r quickstart: stage '{name}' failed (exit {proc.returncode}); see {_log(out, name)}")
                code = code or proc.returncode
        if code:
            return code
    print(f"\nquickstart finished in {(time.time() - start) / 60:.1f} min")
    print(_main_run_summary(out, args))
    print(f"table:  {report / 'report.md'}\nplots:  {', '.join(str(p) for p in sorted(report.glob('*.png')))}")
    return 0


def _stage_argv(name: str, argv: list[str], out: Path, args: argparse.Namespace) -> list[str] | None:
    """The stage's command as it runs now (with ``--resume`` or ``--overwrite``), or None when it is done."""
    state = _state(name, out, args)
    if state == "done":
        print(f"== {name}: done already, skipped")
        return None
    if state == "interrupted":
        argv = [*argv, "--resume"]
    elif state == "restart":  # stopped before its first checkpoint: nothing to keep
        argv = [*argv, "--overwrite"]
    return argv


def _run_stage(name: str, argv: list[str], out: Path, args: argparse.Namespace) -> int:
    """Run one stage in this process; its exit code."""
    from m2r.cli import main

    argv = _stage_argv(name, argv, out, args)
    if argv is None:
        return 0
    print(f"== {name}: m2r {' '.join(argv)}", flush=True)
    code = main(argv)
    if code:
        print(f"m2r quickstart: stage '{name}' failed (exit {code}); fix it and rerun to continue")
    return code


def _log(out: Path, name: str) -> Path:
    return out / f"{name.split(': ', 1)[-1].split(',')[0].lower().replace(' ', '_')}.log"


def _start(name: str, argv: list[str], out: Path, args: argparse.Namespace) -> tuple[str, subprocess.Popen | None]:
    """Start one stage in a second process (its output in ``<out>/<stage>.log``)."""
    argv = _stage_argv(name, argv, out, args)
    if argv is None:
        return name, None
    log = _log(out, name)
    log.parent.mkdir(parents=True, exist_ok=True)
    print(f"== {name} (beside the next stage, log: {log}): m2r {' '.join(argv)}", flush=True)
    with log.open("ab") as fh:
        return name, subprocess.Popen([sys.executable, "-m", "m2r", *argv], stdout=fh, stderr=subprocess.STDOUT)


def _run_dir(out: Path, args: argparse.Namespace, algo: str, mode: str) -> Path:
    from m2r.run_folder import default_run_dir

    cfg = {"env": args.env, "algo": algo, "mode": mode, "obs_mode": "visuotactile", "seed": args.seed}
    return default_run_dir({**cfg, "runs_dir": out / "runs"})


def _main_run_summary(out: Path, args: argparse.Namespace) -> str:
    """The main run's last evaluation: return and expert-normalised score."""
    from m2r.run_folder import EVAL_FILE, read_eval_csv
    from m2r.scores import format_score

    rows = read_eval_csv(_run_dir(out, args, *MAIN_RUN) / EVAL_FILE)
    if not rows:
        return "main run: no evaluation"
    last = rows[-1]
    return (
        f"main run (SAC on the frozen pretrained encoder), {int(last['timesteps'])} env steps: evaluation return "
        f"{last['mean_return']:.1f} ± {last['std_return']:.1f}, expert-normalised score "
        f"{format_score(last.get('score'))} (0: zero action, 1: the scripted expert)"
    )


def _state(stage: str, out: Path, args: argparse.Namespace) -> str:
    """``done``, ``interrupted`` (a run to resume), ``restart`` (pretraining stopped before a checkpoint), ``todo``."""
    from m2r.run_folder import DONE, MODEL_FILE, run_state

    if stage == "pretrain":
        run = out / "pretrain"
        if (run / "encoder.pt").exists():
            return "done"
        if (run / "checkpoints" / "last.ckpt").exists():
            return "interrupted"
        return "restart" if run.is_dir() and any(run.iterdir()) else "todo"
    if stage.startswith("finetune"):
        run = _run_dir(out, args, *(MAIN_RUN if "frozen" in stage else JOINT_RUN))
        if run_state(run) == DONE:
            return "done"
        return "interrupted" if (run / MODEL_FILE).exists() else "todo"
    return "todo"
