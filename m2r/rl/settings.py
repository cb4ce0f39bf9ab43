"""The settings of one RL run (``m2r finetune``), with the library's defaults; light to import.

Each field of :class:`FinetuneSettings` is one ``m2r finetune`` flag (type, default, choices, help and
range check beside it: :func:`m2r.settings.option`), one preset key and one key of the run's
``config.yaml`` (:meth:`FinetuneSettings.config`); :func:`m2r.rl.train.finetune` takes the settings, or the
same options as keyword arguments. SB3 arguments left ``None`` take SB3's defaults.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from m2r.checks import COUNT, NON_NEGATIVE, POSITIVE, POSITIVE_INT, SEED, THREADS, UNIT, WIDTH, Check, Number
from m2r.choices import ARCHITECTURES, LR_SCHEDULES, OBS_MODES
from m2r.rl.algorithms import ALGOS, FAMILIES, MODES, algorithm
from m2r.run_folder import is_variant
from m2r.settings import LAMBDA_KEYS, M2CURLSettings, StageSettings, as_text, lambda_option, option

_M2CURL = M2CURLSettings()


def ent_coef_value(text: str) -> float | str:
    """``--ent-coef``: a number, or SAC's ``auto`` / ``auto_0.1`` (learned, with an initial value)."""
    return text if str(text).startswith("auto") else float(text)


def net_arch_value(text: str) -> list[int]:
    """``--net-arch '256 256'`` (or ``256,256``): the layer sizes."""
    return [int(x) for x in text.replace(",", " ").split()]


GRADIENT_STEPS = Check(lambda v: isinstance(v, int) and not isinstance(v, bool) and (v >= 1 or v == -1),
                       "a whole number >= 1, or -1 (as many as env steps)")  # fmt: skip
ENT_COEF = Check(
    lambda v: (isinstance(v, str) and v.startswith("auto")) or NON_NEGATIVE._ok(v), NON_NEGATIVE.describe()
)
NET_ARCH = Check(lambda v: isinstance(v, list) and all(WIDTH._ok(n) for n in v),
                 "layer sizes, whole numbers from 1 to 65536")  # fmt: skip
VARIANT = Check(is_variant, "a short non-empty text such as 'random-data encoder'")


def _per_family(name: str) -> str:
    """``SAC 0.1, PPO 1``: a joint-training M2CURL setting's default per family, for the help."""
    return ", ".join(f"{f.display} {getattr(f.m2curl_settings(), name):g}" for f in FAMILIES.values())


SB3 = "algorithm (SB3 names; unset = SB3 default)"


@dataclass(frozen=True)
class FinetuneSettings(StageSettings):
    """Everything ``m2r finetune`` takes (see its ``--help``); ``env`` and ``algo`` are required."""

    STAGE = "finetune"

    env: str = option(group="run", help="task id, e.g. m2r/EdgeFollow-v0 (or module:EnvId); required, except on "
                      "--resume --out RUN, which takes it and --algo from the run's config.yaml")  # fmt: skip
    algo: str = option(choices=ALGOS, help="required (except on --resume --out RUN)")
    # None: the algorithm's default (joint for M2CURL, finetune with an encoder, scratch)
    mode: str | None = option(None, choices=MODES,
                              help="default: joint for m2curl_*, finetune with --encoder, else scratch")  # fmt: skip
    encoder: str | None = option(None, help="pretrained encoder (m2r export, Lightning .ckpt or SB3 zip)")
    obs_mode: str = option("visuotactile", choices=OBS_MODES)
    cache_features: bool = option(True, help="frozen mode: encode each observation once, in the env, not in every "
                                  "update")  # fmt: skip
    image_size: int = option(64, check=POSITIVE_INT)
    env_kwargs: dict[str, Any] | None = option(None, type=json.loads, help="extra env kwargs as JSON")
    steps: int = option(100_000, check=POSITIVE_INT, help="total env steps")
    seed: int = option(0, check=SEED)
    n_envs: int = option(1, check=Number(int, 1, 256))
    subproc: bool = option(True, help="run the envs in subprocesses (SubprocVecEnv) when n_envs > 1")
    frame_stack: int = option(1, check=POSITIVE_INT)
    feature_stack: int = option(1, check=POSITIVE_INT, help="frozen mode with cached features: stack the k most "
                                "recent feature vectors (motion for a one-frame encoder)")  # fmt: skip
    eval_freq: int = option(10_000, check=POSITIVE_INT, help="evaluate every N env steps")
    stop_at_score: float | None = option(
        None, help="end training at the first evaluation whose expert-normalised score reaches this"
    )
    eval_episodes: int = option(10, check=POSITIVE_INT)
    final_episodes: int = option(0, check=COUNT, help="after the last step, evaluate the final model on N "
                                 "fresh episodes as `m2r eval` does (seed 12345) into eval_N_episodes.csv")  # fmt: skip
    save_freq: int | None = option(None, check=POSITIVE_INT, help="checkpoint every N env steps (default: eval freq)")
    save_replay_buffer: bool = option(True)
    runs_dir: str = option("data/runs", help="parent of the run folder")
    variant: str | None = option(
        None,
        check=VARIANT,
        help="short text naming what sets this run apart from others of its method, e.g. its encoder's "
        "pretraining ('random-data encoder'): m2r report keeps such runs apart and shows it in the label",
    )
    out: str | None = option(
        None, help="run folder (default: <runs-dir>/<task>__<algo>__<mode>__<obs>[__<λ>][__<variant>]__s<seed>)"
    )
    resume: bool = option(False, action="store_true", help="continue the interrupted run in the run folder (to "
                          "--steps if given, else its own target)")  # fmt: skip
    overwrite: bool = option(False, action="store_true", help="replace an existing run folder")
    device: str = option("auto")
    threads: int | None = option(None, check=THREADS, help="torch threads (default: all usable CPUs)")
    # networks
    features_dim: int = option(512, group="networks", check=WIDTH, help="per-modality features of a fresh encoder")
    architecture: str = option("nature", choices=ARCHITECTURES)
    net_arch: list[int] = option(
        [256, 256], type=net_arch_value, check=NET_ARCH, help="policy/value MLP, e.g. '256 256'"
    )
    # SB3 (None: SB3's default)
    learning_rate: float | None = option(None, group=SB3, check=POSITIVE)
    batch_size: int | None = option(None, check=POSITIVE_INT)
    gamma: float | None = option(None, check=UNIT)
    ent_coef: float | str | None = option(None, type=ent_coef_value, check=ENT_COEF)
    target_entropy: float | None = option(
        None,
        help="SAC with ent_coef auto: the policy entropy the temperature is tuned toward (SB3's default: "
        "minus the action dimension); lower: a more nearly deterministic policy",
    )
    buffer_size: int = option(100_000, check=POSITIVE_INT)
    learning_starts: int | None = option(None, check=COUNT)
    tau: float | None = option(None, check=UNIT)  # SB3's target-network (Polyak) rate
    train_freq: int | None = option(None, check=POSITIVE_INT)
    gradient_steps: int | None = option(None, check=GRADIENT_STEPS)
    target_update_interval: int | None = option(None, check=POSITIVE_INT)
    n_steps: int | None = option(None, check=POSITIVE_INT, help="PPO: env steps per rollout and env; SAC: n-step "
                                 "returns (the critic's target sums N rewards, then bootstraps)")  # fmt: skip
    n_epochs: int | None = option(None, check=POSITIVE_INT)
    gae_lambda: float | None = option(None, check=UNIT)
    clip_range: float | None = option(None, check=POSITIVE)
    vf_coef: float | None = option(None, check=NON_NEGATIVE)
    max_grad_norm: float | None = option(None, check=POSITIVE)
    target_kl: float | None = option(
        None,
        check=POSITIVE,
        help="PPO: end an update's epochs at the first minibatch whose approximate KL from the rollout's "
        "policy exceeds 1.5 × this (RAD-/M2CURL-PPO: measured on the unshifted observations; the official M2CURL "
        "code: 0.1); unset: no cap",
    )
    lr_schedule: str = option(
        "constant",
        choices=LR_SCHEDULES,
        help="linear: the learning rate falls from --learning-rate (SB3's default if unset) to 0 at --steps, "
        "by the steps done, so a resumed run carries on down the same line",
    )
    normalize_obs: bool = option(
        False, help="VecNormalize the non-image observations (state, cached features); saved with the model"
    )
    normalize_reward: bool = option(
        False, help="VecNormalize the rewards by the running std of the discounted return (training only)"
    )
    shape_reward: bool = option(
        False,
        help="train on potential-based shaping of the dense reward, (r_t - r_{t-1}) / (1 - gamma) (docs/rl.md); "
        "evaluation keeps the task's own reward",
    )
    shape_per_goal: bool = option(
        False,
        help="with --shape-reward, on a task with a sequence of goals (ObjectPush): measure each step's progress "
        "against the goal that was current before it, so reaching a goal is not shaped as a penalty for the jump "
        "to the next goal's distance (docs/rl.md)",
    )
    reward_scale: float = option(
        1.0, check=POSITIVE, help="multiply training rewards by this (evaluation and eval.csv keep the task's own)"
    )
    # augmentation (RAD, M2CURL): random shifts in pixels; tactile None: image size / 64
    shift_padding: int = option(
        4, check=COUNT, renamed=("--aug-padding",),
        help="random shift of the visual images of RAD and M2CURL, in pixels (default: 4)",
    )  # fmt: skip
    tactile_shift_padding: int | None = option(
        None, check=COUNT, renamed=("--tactile-aug-padding",),
        help="random shift of the tactile images, in pixels (default: image size / 64, docs/pretrain.md)",
    )  # fmt: skip
    # M2CURL (flat, as config.yaml stores them; beta and temperature None: the family's, from the registry)
    beta: float | None = option(None, group="M2CURL (m2curl_* algos)", check=NON_NEGATIVE,
                                help=f"weight of L_MM (default, the paper's: {_per_family('beta')})")  # fmt: skip
    temperature: float | None = option(
        None, check=POSITIVE, help=f"InfoNCE temperature (default, the paper's: {_per_family('temperature')})"
    )
    momentum: float = option(_M2CURL.momentum, check=UNIT, help="EMA coefficient α")
    lambda_vv: float = lambda_option("vv", check=NON_NEGATIVE)
    lambda_tt: float = lambda_option("tt", check=NON_NEGATIVE)
    lambda_vt: float = lambda_option("vt", check=NON_NEGATIVE)
    lambda_tv: float = lambda_option("tv", check=NON_NEGATIVE)
    proj_dim: int = option(_M2CURL.proj_dim, check=WIDTH, help="output size of the projection heads")
    hidden_dim: int = option(_M2CURL.hidden_dim, check=WIDTH, help="hidden size of the projection heads")
    critic_encoder_copy_interval: int = option(
        1000, check=POSITIVE_INT, help="SAC: copy the actor's encoder into the critic every N gradient steps"
    )

    def __post_init__(self) -> None:
        as_text(self, "encoder", "runs_dir", "out")

    def resolved(self) -> FinetuneSettings:
        """A copy with β and the temperature set (the algorithm family's defaults where unset)."""
        base = algorithm(self.algo).base.m2curl_settings()
        beta = base.beta if self.beta is None else self.beta
        temperature = base.temperature if self.temperature is None else self.temperature
        return dataclasses.replace(self, beta=beta, temperature=temperature)

    def m2curl(self) -> M2CURLSettings:
        """The M2CURL settings of the run (β and the temperature: the family's defaults where unset)."""
        r = self.resolved()
        keys = ("beta", "temperature", "momentum", *LAMBDA_KEYS, "proj_dim", "hidden_dim")
        return M2CURLSettings.from_flat({k: getattr(r, k) for k in keys})


def complete_config(values: Mapping[str, Any]) -> dict[str, Any]:
    """A complete run config from partial or older options (a saved ``config.yaml``, a caller's dict)."""
    return FinetuneSettings.from_config(values).config()
