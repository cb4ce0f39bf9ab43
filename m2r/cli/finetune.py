"""``m2r finetune``: SAC/PPO on a task with frozen, fine-tuned or jointly trained (M2CURL) encoders.

    m2r finetune --config edge_follow_sac --algo m2curl_sac --seed 0
    m2r finetune --config edge_follow_sac --algo sac --mode frozen --encoder data/pretrain/edge/encoder.pt

The presets in ``rl/`` hold one family's settings (SAC or PPO) per task, shared by the method and its
baselines; ``--algo`` picks which. Rerun an interrupted run with the same command plus ``--resume``.
"""

from __future__ import annotations

import argparse
import json

from m2r.choices import ARCHITECTURES, LR_SCHEDULES, OBS_MODES
from m2r.cli.flags import add_lambda_arguments, add_shift_arguments
from m2r.rl.algorithms import ALGOS, FAMILIES, MODES
from m2r.rl.settings import FinetuneSettings
from m2r.settings import default


def _ent_coef(text: str) -> float | str:
    """A number, or SAC's ``auto`` / ``auto_0.1`` (learned, with an initial value)."""
    return text if str(text).startswith("auto") else float(text)


def _net_arch(text: str) -> list[int]:
    return [int(x) for x in text.replace(",", " ").split()]


SB3_HELP = {  # what an SB3 option does where its name does not say it
    "target-kl": "PPO: end an update's epochs at the first minibatch whose approximate KL from the rollout's "
    "policy exceeds 1.5 × this (RAD-/M2CURL-PPO: measured on the unshifted observations; the official M2CURL "
    "code: 0.1); unset: no cap",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    D = FinetuneSettings
    g = parser.add_argument_group("run")
    g.add_argument("--env", type=str, help="task id, e.g. m2r/EdgeFollow-v0 (or module:EnvId); required, except on "
                   "--resume --out RUN, which takes it and --algo from the run's config.yaml")  # fmt: skip
    g.add_argument("--algo", choices=ALGOS, help="required (except on --resume --out RUN)")
    g.add_argument("--mode", choices=MODES, help="default: joint for m2curl_*, finetune with --encoder, else scratch")
    g.add_argument("--encoder", type=str, help="pretrained encoder (m2r export, Lightning .ckpt or SB3 zip)")
    g.add_argument("--obs-mode", default=D.obs_mode, choices=OBS_MODES)
    g.add_argument("--cache-features", action=argparse.BooleanOptionalAction, default=D.cache_features,
                   help="frozen mode: encode each observation once, in the env, not in every update")  # fmt: skip
    g.add_argument("--image-size", type=int, default=D.image_size)
    g.add_argument("--env-kwargs", type=json.loads, default=D.env_kwargs, help="extra env kwargs as JSON")
    g.add_argument("--steps", type=int, default=D.steps, help="total env steps")
    g.add_argument("--seed", type=int, default=D.seed)
    g.add_argument("--n-envs", type=int, default=D.n_envs)
    g.add_argument("--subproc", action=argparse.BooleanOptionalAction, default=D.subproc,
                   help="run the envs in subprocesses (SubprocVecEnv) when n_envs > 1")  # fmt: skip
    g.add_argument("--frame-stack", type=int, default=D.frame_stack)
    g.add_argument("--feature-stack", type=int, default=D.feature_stack,
                   help="frozen mode with cached features: stack the k most recent feature vectors (motion for "
                   "a one-frame encoder)")  # fmt: skip
    g.add_argument("--eval-freq", type=int, default=D.eval_freq, help="evaluate every N env steps")
    g.add_argument(
        "--stop-at-score",
        type=float,
        default=D.stop_at_score,
        help="end training at the first evaluation whose expert-normalised score reaches this",
    )
    g.add_argument("--eval-episodes", type=int, default=D.eval_episodes)
    g.add_argument(
        "--save-freq", type=int, default=D.save_freq, help="checkpoint every N env steps (default: eval freq)"
    )
    g.add_argument("--save-replay-buffer", action=argparse.BooleanOptionalAction, default=D.save_replay_buffer)
    g.add_argument("--runs-dir", type=str, default=D.runs_dir, help="parent of the run folder")
    g.add_argument(
        "--variant",
        type=str,
        default=D.variant,
        help="short text naming what sets this run apart from others of its method, e.g. its encoder's "
        "pretraining ('random-data encoder'): m2r report keeps such runs apart and shows it in the label",
    )
    g.add_argument(
        "--out",
        type=str,
        help="run folder (default: <runs-dir>/<task>__<algo>__<mode>__<obs>[__<λ>][__<variant>]__s<seed>)",
    )
    g.add_argument(
        "--resume",
        action="store_true",
        help="continue the interrupted run in the run folder (to --steps if given, else its own target)",
    )
    g.add_argument("--overwrite", action="store_true", help="replace an existing run folder")
    g.add_argument("--device", type=str, default=D.device)
    g.add_argument("--threads", type=int, default=D.threads, help="torch threads (default: all usable CPUs)")

    n = parser.add_argument_group("networks")
    n.add_argument("--features-dim", type=int, default=D.features_dim, help="per-modality features of a fresh encoder")
    n.add_argument("--architecture", default=D.architecture, choices=ARCHITECTURES)
    n.add_argument(
        "--net-arch", type=_net_arch, default=default(D, "net_arch"), help="policy/value MLP, e.g. '256 256'"
    )

    a = parser.add_argument_group("algorithm (SB3 names; unset = SB3 default)")
    for name, typ in [("learning-rate", float), ("batch-size", int), ("gamma", float), ("ent-coef", _ent_coef),
                      ("buffer-size", int), ("learning-starts", int), ("tau", float), ("train-freq", int),
                      ("gradient-steps", int), ("target-update-interval", int), ("n-steps", int),
                      ("n-epochs", int), ("gae-lambda", float), ("clip-range", float), ("vf-coef", float),
                      ("max-grad-norm", float), ("target-kl", float)]:  # fmt: skip
        a.add_argument(f"--{name}", type=typ, default=default(D, name.replace("-", "_")), help=SB3_HELP.get(name))
    a.add_argument(
        "--lr-schedule",
        choices=LR_SCHEDULES,
        default=D.lr_schedule,
        help="linear: the learning rate falls from --learning-rate (SB3's default if unset) to 0 at --steps, "
        "by the steps done, so a resumed run carries on down the same line",
    )
    a.add_argument(
        "--normalize-obs",
        action=argparse.BooleanOptionalAction,
        default=D.normalize_obs,
        help="VecNormalize the non-image observations (state, cached features); saved with the model",
    )
    a.add_argument(
        "--normalize-reward",
        action=argparse.BooleanOptionalAction,
        default=D.normalize_reward,
        help="VecNormalize the rewards by the running std of the discounted return (training only)",
    )
    a.add_argument(
        "--shape-reward",
        action=argparse.BooleanOptionalAction,
        default=D.shape_reward,
        help="train on potential-based shaping of the dense reward, (r_t - r_{t-1}) / (1 - gamma) (docs/rl.md); "
        "evaluation keeps the task's own reward",
    )
    a.add_argument(
        "--reward-scale",
        type=float,
        default=D.reward_scale,
        help="multiply training rewards by this (evaluation and eval.csv keep the task's own)",
    )
    add_shift_arguments(a, "aug", D, "of RAD and M2CURL", int)

    m = parser.add_argument_group("M2CURL (m2curl_* algos)")
    per_family = {
        k: ", ".join(f"{f.display} {getattr(f, k):g}" for f in FAMILIES.values()) for k in ("beta", "temperature")
    }
    m.add_argument(
        "--beta", type=float, default=D.beta, help=f"weight of L_MM (default, the paper's: {per_family['beta']})"
    )
    m.add_argument("--temperature", type=float, default=D.temperature,
                   help=f"InfoNCE τ (default, the paper's: {per_family['temperature']})")  # fmt: skip
    m.add_argument("--momentum", type=float, default=D.momentum, help="EMA coefficient α")
    add_lambda_arguments(m, D, float)
    m.add_argument("--proj-dim", type=int, default=D.proj_dim, help="output size of the projection heads")
    m.add_argument("--hidden-dim", type=int, default=D.hidden_dim, help="hidden size of the projection heads")
    m.add_argument("--critic-encoder-copy-interval", type=int, default=D.critic_encoder_copy_interval,
                   help="SAC: copy the actor's encoder into the critic every N gradient steps")  # fmt: skip


def run(args: argparse.Namespace) -> int:
    from m2r.config import effective_config
    from m2r.rl.train import finetune

    cfg = effective_config(args)
    # a resume warns only about options the user set (flags, preset), not about defaults; its new steps
    # target comes from --steps alone, not from a preset's steps (which may differ from the run's own target)
    given = getattr(args, "_given", None)
    if given is not None and args.resume and "steps" in getattr(args, "_from_preset", ()):
        given = given - {"steps"}
    finetune(cfg, given=given)  # a FinetuneError (bad options) is one line from m2r.cli.main
    return 0


def outputs(args: argparse.Namespace) -> list:
    """The run folder (removed again if the run fails on bad input before it was made)."""
    from m2r.rl.train import resolve_mode
    from m2r.run_folder import default_run_dir

    if args.out:
        return [args.out]
    if not (args.env and args.algo):  # the run fails before it makes a folder
        return []
    return [default_run_dir({**vars(args), "mode": resolve_mode(vars(args))})]
