"""``m2r bench rl``: training throughput per algorithm and mode (env steps/s, gradient updates/s).

Each configuration builds the real model of ``m2r finetune`` on one env, warms up, then times
``learn`` (env steps/s, updates included) and ``train`` alone (updates/s; PPO: minibatch steps/s).
"""

from __future__ import annotations

import argparse
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from m2r.bench.common import machine, markdown_table
from m2r.rl.algorithms import ALGORITHMS, FAMILIES, algorithm, find
from m2r.settings import StageSettings, option

# Per family: plain (scratch and frozen), then each addition in its default mode (RAD scratch, M2CURL joint).
CONFIGS = [
    (a.name, mode)
    for fam in FAMILIES
    for a in sorted((a for a in ALGORITHMS.values() if a.family == fam), key=lambda a: -a.kind)
    for mode in (("scratch", "frozen") if a.kind == 2 else (a.default_mode(),))
]


@dataclass(kw_only=True)
class RLBenchSettings(StageSettings):
    """Everything ``m2r bench rl`` takes (see its ``--help``)."""

    STAGE = "bench rl"

    env: str = option("m2r/EdgeFollow-v0")
    sizes: list[int] = option([64, 128])
    algos: list[str] = option([f"{a}:{m}" for a, m in CONFIGS], help="algo:mode pairs")
    steps: int = option(256, help="timed env steps per configuration")
    batch_size: int = option(64)
    threads: int = option(1)
    device: str = option("cpu")
    out: str | None = option(None, help="also write the table as Markdown to this file")
    time_to_score: float | None = option(
        None, metavar="SCORE", help="instead: env steps and wall clock until the runs under --runs first reach SCORE"
    )
    runs: list[str] = option(["data/runs"], help="run folders for --time-to-score")


SETTINGS = RLBenchSettings  # m2r bench rl's flags: one per field (m2r.cli.bench)


def _config(env: str, algo: str, mode: str, size: int, encoder: str | None, args: argparse.Namespace) -> dict:
    from m2r.rl.settings import FinetuneSettings

    settings = FinetuneSettings(
        env=env, algo=algo, mode=mode, image_size=size, batch_size=args.batch_size, learning_starts=args.batch_size,
        buffer_size=5000, n_steps=128, n_epochs=1, device=args.device, encoder=encoder,
    )  # fmt: skip
    return settings.resolved().config()


def _encoder(size: int, folder: Path) -> str:
    from m2r.checkpoint import save_encoder
    from m2r.nn.encoders import MultimodalEncoder

    spec = {"tactile": {"in_channels": 1, "image_size": size}, "visual": {"in_channels": 3, "image_size": size}}
    return str(save_encoder(folder / f"encoder{size}.pt", MultimodalEncoder.build(spec)))


def measure(cfg: dict, steps: int, run_dir: Path) -> tuple[float, float]:
    """(env steps/s of learn, gradient updates/s of train), with the envs exactly as `m2r finetune` makes them."""
    from m2r.checkpoint import load_encoder, save_encoder
    from m2r.rl.build import build_model, caches_features, make_run_env
    from m2r.run_folder import ENCODER_FILE

    if caches_features(cfg):  # frozen: the run folder holds the encoder its envs apply
        save_encoder(run_dir / ENCODER_FILE, load_encoder(cfg["encoder"]))
    venv = make_run_env(cfg, run_dir, 1, 0, subproc=False)
    model = build_model(cfg, venv)
    model.learn(max(cfg["batch_size"] * 2, 128))  # fill the buffer / one rollout, warm up
    t0 = time.perf_counter()
    start = model.num_timesteps
    model.learn(steps, reset_num_timesteps=False)
    env_rate = (model.num_timesteps - start) / (time.perf_counter() - t0)
    if algorithm(cfg["algo"]).base.off_policy:  # SAC: gradient steps on replayed batches
        n = 32
        t0 = time.perf_counter()
        model.train(gradient_steps=n, batch_size=cfg["batch_size"])
        upd_rate = n / (time.perf_counter() - t0)
    else:
        n0 = model._n_updates
        t0 = time.perf_counter()
        model.train()  # n_epochs x (n_steps / batch) minibatch steps
        minibatches = (model._n_updates - n0) * (model.n_steps // model.batch_size)
        upd_rate = minibatches / (time.perf_counter() - t0)
    venv.close()
    return env_rate, upd_rate


def run(args: argparse.Namespace) -> int:
    args = RLBenchSettings.from_args(args)  # the benchmark's settings, by the names of its flags
    if args.time_to_score is not None:
        from m2r.bench.time_to_score import time_to_score_table

        header, rows = time_to_score_table(args.runs, args.time_to_score)
        text = (f"Time to an expert-normalised score of {args.time_to_score:g}: the first evaluation at or above it, "
                f"mean over the seeds (when all reach it); wall clock of the RL run, evaluations included.\n\n"
                + markdown_table(header, rows))  # fmt: skip
        print(text)
        if args.out:
            Path(args.out).write_text(text + "\n")
        return 0
    from tqdm import tqdm

    from m2r.runtime import configure_torch

    configure_torch(args.threads)
    rows, rates = [], {}
    with tempfile.TemporaryDirectory() as tmp:
        pairs = [tuple(p.split(":")) for p in args.algos]
        for size in args.sizes:
            encoder = _encoder(size, Path(tmp))
            for algo, mode in tqdm(pairs, desc=f"bench rl {size}px", unit="config"):
                cfg = _config(args.env, algo, mode, size, encoder if mode in ("frozen", "finetune") else None, args)
                env_rate, upd_rate = measure(cfg, args.steps, Path(tmp))
                rates[(algo, mode, size)] = (env_rate, upd_rate)
                rows.append([algo, mode, size, env_rate, upd_rate])
    ratios = []
    for size in args.sizes:
        for fam in FAMILIES:
            plain, rad_algo, m2curl = (find(fam, *adds) for adds in ((False, False), (True, False), (True, True)))
            frozen = plain and rates.get((plain.name, "frozen", size))
            joint = m2curl and rates.get((m2curl.name, "joint", size))
            rad = rad_algo and rates.get((rad_algo.name, "scratch", size))
            if frozen and joint:
                name = f"{FAMILIES[fam].display} frozen / M2CURL joint, env steps/s"
                ratios.append([name, size, f"{frozen[0] / joint[0]:.2f}x"])
            if rad and joint:
                ratios.append([f"M2CURL / RAD cost per update ({FAMILIES[fam].display})", size,
                               f"{rad[1] / joint[1]:.2f}x"])  # fmt: skip
    text = "\n\n".join([
        f"Machine: {machine()}; torch threads {args.threads}; batch {args.batch_size}; env {args.env} (visuotactile)",
        markdown_table(["algo", "mode", "size", "env steps/s (learn)", "updates/s (train)"], rows),
        markdown_table(["ratio", "size", "value"], ratios),
    ])  # fmt: skip
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    return 0
