"""``m2r finetune``: SAC/PPO on a task with frozen, fine-tuned or jointly trained (M2CURL) encoders.

    m2r finetune --config rl/edge_follow_sac.yaml --algo m2curl_sac --seed 0
    m2r finetune --config rl/edge_follow_sac.yaml --algo sac --mode frozen --encoder data/pretrain/edge/encoder.pt

The presets in ``rl/`` hold one family's settings (SAC or PPO) per task, shared by the method and its
baselines; ``--algo`` picks which. Rerun an interrupted run with the same command plus ``--resume``.
"""

from __future__ import annotations

import argparse
import json

from m2r.rl.options import ALGOS, MODES, OBS_MODES


def _ent_coef(text: str) -> float | str:
    """A number, or SAC's ``auto`` / ``auto_0.1`` (learned, with an initial value)."""
    return text if str(text).startswith("auto") else float(text)


def _net_arch(text: str) -> list[int]:
    return [int(x) for x in text.replace(",", " ").split()]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("run")
    g.add_argument("--env", required=True, help="task id, e.g. m2r/EdgeFollow-v0 (or module:EnvId)")
    g.add_argument("--algo", required=True, choices=ALGOS)
    g.add_argument("--mode", choices=MODES, help="default: joint for m2curl_*, finetune with --encoder, else scratch")
    g.add_argument("--encoder", help="pretrained encoder (m2r export, Lightning .ckpt or SB3 zip)")
    g.add_argument("--obs-mode", default="visuotactile", choices=OBS_MODES)
    g.add_argument("--cache-features", action=argparse.BooleanOptionalAction, default=True,
                   help="frozen mode: encode each observation once, in the env, not in every update")  # fmt: skip
    g.add_argument("--image-size", type=int, default=64)
    g.add_argument("--env-kwargs", type=json.loads, default=None, help="extra env kwargs as JSON")
    g.add_argument("--steps", type=int, default=100_000, help="total env steps")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--n-envs", type=int, default=1)
    g.add_argument("--subproc", action=argparse.BooleanOptionalAction, default=True,
                   help="run the envs in subprocesses (SubprocVecEnv) when n_envs > 1")  # fmt: skip
    g.add_argument("--frame-stack", type=int, default=1)
    g.add_argument("--eval-freq", type=int, default=10_000, help="evaluate every N env steps")
    g.add_argument(
        "--stop-at-score",
        type=float,
        default=None,
        help="end training at the first evaluation whose expert-normalised score reaches this",
    )
    g.add_argument("--eval-episodes", type=int, default=10)
    g.add_argument("--save-freq", type=int, default=None, help="checkpoint every N env steps (default: eval freq)")
    g.add_argument("--save-replay-buffer", action=argparse.BooleanOptionalAction, default=True)
    g.add_argument("--runs-dir", default="data/runs", help="parent of the run folder")
    g.add_argument(
        "--variant",
        default=None,
        help="short text naming what sets this run apart from others of its method, e.g. its encoder's "
        "pretraining ('random-data encoder'): m2r report keeps such runs apart and shows it in the label",
    )
    g.add_argument("--out", help="run folder (default: <runs-dir>/<task>__<algo>__<mode>__<obs>[__<variant>]__s<seed>)")
    g.add_argument("--resume", action="store_true", help="continue the interrupted run in the run folder")
    g.add_argument("--overwrite", action="store_true", help="replace an existing run folder")
    g.add_argument("--device", default="auto")
    g.add_argument("--threads", type=int, default=None, help="torch threads (default: all usable CPUs)")

    n = parser.add_argument_group("networks")
    n.add_argument("--features-dim", type=int, default=512, help="per-modality features of a fresh encoder")
    n.add_argument("--architecture", default="nature", choices=["nature", "curl"])
    n.add_argument("--net-arch", type=_net_arch, default=[256, 256], help="policy/value MLP, e.g. '256 256'")

    a = parser.add_argument_group("algorithm (SB3 names; unset = SB3 default)")
    for name, typ in [("learning-rate", float), ("batch-size", int), ("gamma", float), ("ent-coef", _ent_coef),
                      ("buffer-size", int), ("learning-starts", int), ("tau", float), ("train-freq", int),
                      ("gradient-steps", int), ("target-update-interval", int), ("n-steps", int),
                      ("n-epochs", int), ("gae-lambda", float), ("clip-range", float), ("vf-coef", float),
                      ("max-grad-norm", float), ("target-kl", float)]:  # fmt: skip
        a.add_argument(f"--{name}", type=typ, default=None)
    a.set_defaults(buffer_size=100_000)
    a.add_argument(
        "--normalize-obs",
        action=argparse.BooleanOptionalAction,
        default=False,
        help="VecNormalize the non-image observations (state, cached features); saved with the model",
    )
    a.add_argument(
        "--normalize-reward",
        action=argparse.BooleanOptionalAction,
        default=False,
        help="VecNormalize the rewards by the running std of the discounted return (training only)",
    )
    a.add_argument(
        "--shape-reward",
        action=argparse.BooleanOptionalAction,
        default=False,
        help="train on potential-based shaping of the dense reward, (r_t - r_{t-1}) / (1 - gamma) (docs/rl.md); "
        "evaluation keeps the task's own reward",
    )
    a.add_argument(
        "--reward-scale",
        type=float,
        default=1.0,
        help="multiply training rewards by this (evaluation and eval.csv keep the task's own)",
    )
    a.add_argument("--aug-padding", type=int, default=4, help="random shift of RAD/M2CURL, visual images (pixels)")
    a.add_argument("--tactile-aug-padding", type=int, default=None,
                   help="random shift of the tactile images (default: image size / 64, docs/rl.md)")  # fmt: skip

    m = parser.add_argument_group("M2CURL (m2curl_* algos)")
    m.add_argument("--beta", type=float, default=None, help="weight of L_MM (paper: SAC 0.1, PPO 1)")
    m.add_argument("--temperature", type=float, default=None, help="InfoNCE τ (paper: SAC 0.1, PPO 0.05)")
    m.add_argument("--momentum", type=float, default=0.99, help="EMA coefficient α")
    for term in ("vv", "tt", "vt", "tv"):
        m.add_argument(f"--lambda-{term}", type=float, default=1.0)
    m.add_argument("--proj-dim", type=int, default=128)
    m.add_argument("--hidden-dim", type=int, default=2048)
    m.add_argument("--critic-encoder-copy-interval", type=int, default=1000,
                   help="SAC: copy the actor's encoder into the critic every N gradient steps")  # fmt: skip


def run(args: argparse.Namespace) -> int:
    from m2r.config import effective_config
    from m2r.rl.train import finetune

    cfg = effective_config(args)
    if cfg["beta"] is None:
        cfg["beta"] = 0.1 if cfg["algo"].endswith("sac") else 1.0
    if cfg["temperature"] is None:
        cfg["temperature"] = 0.1 if cfg["algo"].endswith("sac") else 0.05
    # a resume warns only about options the user set (flags, preset), not about defaults
    finetune(cfg, given=getattr(args, "_given", None))  # a FinetuneError (bad options) is one line from m2r.cli.main
    return 0


def outputs(args: argparse.Namespace) -> list:
    """The run folder (removed again if the run fails on bad input before it was made)."""
    from m2r.rl.train import default_run_dir, resolve_mode

    return [args.out or default_run_dir({**vars(args), "mode": resolve_mode(vars(args))})]
