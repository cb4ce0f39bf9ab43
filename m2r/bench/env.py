"""``m2r bench env``: steps/s per task x obs mode x image size, one process and SubprocVecEnv.

Also splits a visuotactile step into its parts (physics, visual render, tactile render) and times
resets. Actions are seeded uniform samples, as in the Tactile Gym 2 measurements we compare with.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import gymnasium as gym
import numpy as np
import pybullet as p

from m2r.bench.common import machine, markdown_table
from m2r.choices import BASIC_OBS_MODES
from m2r.settings import StageSettings, option
from m2r.tasks import TASKS

TACTILE_GYM_2 = {  # Tactile Gym 2 (ac-93/tactile_gym), steps/s on 2 CPU cores, 128x128, TinyRenderer
    ("m2r/ObjectPush-v0", "visuotactile"): 11.3, ("m2r/EdgeFollow-v0", "visuotactile"): 12.6,
    ("m2r/SurfaceFollowVert-v0", "visuotactile"): 12.2, ("m2r/ObjectPush-v0", "tactile"): 24.2,
    ("m2r/EdgeFollow-v0", "tactile"): 27.0, ("m2r/SurfaceFollowVert-v0", "tactile"): 26.6,
    ("m2r/ObjectPush-v0", "visual"): 19.2, ("m2r/EdgeFollow-v0", "visual"): 23.1,
    ("m2r/SurfaceFollowVert-v0", "visual"): 20.7, ("m2r/ObjectPush-v0", "state"): 350.0,
    ("m2r/EdgeFollow-v0", "state"): 849.0, ("m2r/SurfaceFollowVert-v0", "state"): 812.0,
}  # fmt: skip


@dataclass(kw_only=True)
class EnvBenchSettings(StageSettings):
    """Everything ``m2r bench env`` takes (see its ``--help``)."""

    STAGE = "bench env"

    tasks: list[str] = option(list(TASKS))
    modes: list[str] = option(list(BASIC_OBS_MODES))
    sizes: list[int] = option([64, 128])
    steps: int = option(300, help="timed steps per configuration")
    workers: int = option(2, help="SubprocVecEnv workers (0 = skip)")
    out: str | None = option(None, help="also write the tables as Markdown to this file")


SETTINGS = EnvBenchSettings  # m2r bench env's flags: one per field (m2r.cli.bench)


def _make(env_id: str, mode: str, size: int):
    import m2r.envs  # noqa: F401 - registers the tasks in worker processes too

    return gym.make(env_id, obs_mode=mode, image_size=size)


def single_process(env_id: str, mode: str, size: int, steps: int) -> tuple[float, float]:
    """(steps/s, mean reset seconds) with resets excluded from the step time."""
    env = _make(env_id, mode, size)
    env.reset(seed=0)
    env.action_space.seed(0)
    step_time, resets = 0.0, []
    for _ in range(steps):
        action = env.action_space.sample()
        t0 = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        step_time += time.perf_counter() - t0
        if terminated or truncated:
            t0 = time.perf_counter()
            env.reset()
            resets.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    env.reset()
    resets.append(time.perf_counter() - t0)
    env.close()
    return steps / step_time, float(np.mean(resets))


def breakdown(env_id: str, size: int, steps: int) -> tuple[float, float, float]:
    """Milliseconds per step of physics (control + 24 sub-steps), visual and tactile render."""
    env = _make(env_id, "visuotactile", size)
    env.reset(seed=0)
    task = env.unwrapped
    times = np.zeros(3)
    for _ in range(steps):
        t0 = time.perf_counter()
        task.arm.command_twist(np.zeros(3), np.zeros(3))
        for _ in range(24):
            p.stepSimulation(physicsClientId=task.client)
        t1 = time.perf_counter()
        task.camera.image()
        t2 = time.perf_counter()
        task.sensor.image(*task.arm.tcp_pose())
        times += [t1 - t0, t2 - t1, time.perf_counter() - t2]
    env.close()
    return tuple(1000.0 * times / steps)


def vectorized(env_id: str, mode: str, size: int, steps: int, workers: int) -> float:
    """Total env steps/s of a SubprocVecEnv with ``workers`` processes."""
    from functools import partial

    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = SubprocVecEnv([partial(_make, env_id, mode, size) for _ in range(workers)])
    venv.seed(0)
    venv.reset()
    rng = np.random.default_rng(0)
    n = max(1, steps // workers)
    t0 = time.perf_counter()
    for _ in range(n):
        venv.step(rng.uniform(-1, 1, (workers, 2)).astype(np.float32))
    rate = n * workers / (time.perf_counter() - t0)
    venv.close()
    return rate


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    args = EnvBenchSettings.from_args(args)  # the benchmark's settings, by the names of its flags
    rows, parts = [], []
    configs = [(t, m, s) for t in args.tasks for s in args.sizes for m in args.modes]
    for env_id, mode, size in tqdm(configs, desc="bench env", unit="config"):
        rate, reset = single_process(env_id, mode, size, args.steps)
        vec = vectorized(env_id, mode, size, args.steps, args.workers) if args.workers else float("nan")
        ref = TACTILE_GYM_2.get((env_id, mode)) if size == 128 else None
        ratio = f"{rate / ref:.1f}x" if ref else "-"
        rows.append([env_id, mode, size, rate, vec, ratio, f"{1000 * reset:.1f}"])
    for env_id in args.tasks:
        for size in args.sizes:
            parts.append([env_id, size, *(f"{v:.2f}" for v in breakdown(env_id, size, min(args.steps, 200)))])
    text = "\n\n".join(
        [
            f"Machine: {machine()}",
            markdown_table(
                ["task", "obs mode", "size", "steps/s (1 proc)", f"steps/s ({args.workers} workers)",
                 "vs Tactile Gym 2 (128)", "reset ms"], rows,
            ),
            "Where a visuotactile step's time goes (ms per step):",
            markdown_table(["task", "size", "physics", "visual render", "tactile render"], parts),
        ]
    )  # fmt: skip
    print(text)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text + "\n")
    return 0
