"""``m2r render``: an expert episode of a task as a PNG (visual beside tactile) and optionally a GIF."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path

from m2r.checks import NON_NEGATIVE, POSITIVE_INT, SEED, Number
from m2r.cli.flags import add_settings_flags
from m2r.errors import InputError
from m2r.settings import StageSettings, option
from m2r.tasks import make_env


@dataclass(kw_only=True)
class RenderSettings(StageSettings):
    """Everything ``m2r render`` takes (see its ``--help``)."""

    STAGE = "render"

    env: str = option(required=True, help="task id, e.g. m2r/EdgeFollow-v0")
    out: Path = option(required=True, help="PNG to write (a contact sheet of frames)")
    gif: Path | None = option(None, help="also write the whole episode as a GIF")
    image_size: int = option(128, type=POSITIVE_INT)
    seed: int = option(0, type=SEED)
    noise: float = option(0.0, type=NON_NEGATIVE, help="expert action noise (std)")
    frames: int = option(6, type=Number(int, 1, 1000), help="frames on the contact sheet")
    max_steps: int | None = option(None, type=POSITIVE_INT, help="stop the episode early")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per field of :class:`RenderSettings`."""
    add_settings_flags(parser, RenderSettings)


def outputs(args: argparse.Namespace) -> list[Path]:
    return [args.out, args.gif]


def _check_suffixes(args: argparse.Namespace) -> None:
    """The picture formats follow the file names: say so before the episode is played."""
    from PIL import Image

    known = Image.registered_extensions()
    if args.out.suffix.lower() not in known:
        raise InputError(f"--out {args.out}: expected a picture file name such as sheet.png, got suffix "
                         f"{args.out.suffix or 'none'!r}")  # fmt: skip
    if args.gif is not None and args.gif.suffix.lower() != ".gif":
        raise InputError(f"--gif {args.gif}: expected a file name ending in .gif")
    for path in (args.out, args.gif):
        if path is not None and path.is_dir():
            raise InputError(f"{path} is a folder; expected a file name")


def run(args: argparse.Namespace) -> int:
    import m2r.envs
    from m2r.envs.viz import contact_sheet, record_episode, write_gif

    args = RenderSettings.from_args(args)  # the command's settings, by the names of its flags
    _check_suffixes(args)
    env = make_env(args.env, {"obs_mode": "visuotactile", "image_size": args.image_size})
    try:
        policy = m2r.envs.expert_policy(env, noise=args.noise, seed=args.seed)
    except (TypeError, ValueError, KeyError) as err:
        env.close()
        raise InputError(f"--env {args.env}: no scripted expert to render with ({err})") from None
    frames, total = record_episode(env, policy, args.seed, args.max_steps)
    env.close()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    contact_sheet(frames, args.frames).save(args.out)
    print(f"{args.env}: {len(frames) - 1} steps, return {total:.2f} -> {args.out}")
    if args.gif:
        args.gif.parent.mkdir(parents=True, exist_ok=True)
        write_gif(frames, args.gif)
        print(f"GIF -> {args.gif}")
    return 0
