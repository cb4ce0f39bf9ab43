"""``m2r render``: an expert episode of a task as a PNG (visual beside tactile) and optionally a GIF."""

from __future__ import annotations

import argparse
from pathlib import Path

import gymnasium as gym


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--env", required=True, help="task id, e.g. m2r/EdgeFollow-v0")
    parser.add_argument("--out", required=True, type=Path, help="PNG to write (a contact sheet of frames)")
    parser.add_argument("--gif", type=Path, help="also write the whole episode as a GIF")
    parser.add_argument("--image-size", type=int, default=128)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--noise", type=float, default=0.0, help="expert action noise (std)")
    parser.add_argument("--frames", type=int, default=6, help="frames on the contact sheet")
    parser.add_argument("--max-steps", type=int, help="stop the episode early")


def run(args: argparse.Namespace) -> int:
    import m2r.envs
    from m2r.envs.viz import contact_sheet, record_episode, write_gif

    env = gym.make(args.env, obs_mode="visuotactile", image_size=args.image_size)
    policy = m2r.envs.expert_policy(env, noise=args.noise, seed=args.seed)
    frames, total = record_episode(env, policy, args.seed, args.max_steps)
    env.close()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    contact_sheet(frames, args.frames).save(args.out)
    print(f"{args.env}: {len(frames) - 1} steps, return {total:.2f} -> {args.out}")
    if args.gif:
        write_gif(frames, args.gif)
        print(f"GIF -> {args.gif}")
    return 0
