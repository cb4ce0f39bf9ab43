"""What a collection did (:class:`CollectResult`), its progress bar, and the lines ``m2r collect`` ends with."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np


@dataclass
class CollectResult:
    """What :func:`collect` did."""

    out: Path
    shards: list[Path]
    requested: int  # episodes of this machine's slice
    skipped: int  # already present (resume)
    episodes: int = 0  # collected now
    steps: int = 0
    seconds: float = 0.0
    returns: list[float] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)
    successes: list[bool] = field(default_factory=list)
    interrupted: bool = False
    repaired: list[Path] = field(default_factory=list)

    @property
    def steps_per_second(self) -> float:
        return self.steps / self.seconds if self.seconds > 0 else 0.0


class Progress:
    """The parent's tqdm bar: episodes, steps/s, ETA."""

    def __init__(self, total: int, initial: int, enabled: bool, result: CollectResult):
        from tqdm import tqdm

        self.result = result
        self.t0 = time.monotonic()
        self.bar = tqdm(
            total=total,
            initial=initial,
            unit="ep",
            desc="collect",
            disable=not enabled,
            dynamic_ncols=True,
            mininterval=0.5 if sys.stderr.isatty() else 15,
        )
        self._steps = 0

    def __call__(self, msg: tuple) -> None:
        kind = msg[0]
        if kind == "steps":
            self._steps += msg[2]
        elif kind == "episode":
            _, _, _index, length, ret, success = msg
            r = self.result
            r.episodes += 1
            r.returns.append(float(ret))
            r.lengths.append(int(length))
            if success is not None:
                r.successes.append(bool(success))
            self.bar.update(1)
        else:
            return
        dt = max(time.monotonic() - self.t0, 1e-9)
        self.bar.set_postfix_str(f"{self._steps} steps, {self._steps / dt:.1f} steps/s", refresh=False)

    def close(self) -> None:
        self.result.steps = self._steps
        self.result.seconds = time.monotonic() - self.t0
        self.bar.close()


def summary(result: CollectResult) -> str:
    """The closing lines ``m2r collect`` prints."""
    from m2r.data.summary import human_bytes, human_seconds

    r = result
    lines = []
    head = "interrupted after" if r.interrupted else "collected"
    lines.append(
        f"{head} {r.episodes} episodes, {r.steps} steps in {human_seconds(r.seconds)} "
        f"({r.steps_per_second:.1f} steps/s)"
    )
    if r.skipped:
        lines.append(f"resumed: {r.skipped} of {r.requested} episodes were already there")
    if r.repaired:
        lines.append(f"repaired after a crash: {', '.join(map(str, r.repaired))}")
    if r.returns:
        a = np.asarray(r.returns)
        line = f"return {a.mean():.3f} ± {a.std():.3f} (min {a.min():.3f}, max {a.max():.3f})"
        line += f"; length {np.mean(r.lengths):.1f}"
        if r.successes:
            line += f"; success {100 * np.mean(r.successes):.0f}%"
        lines.append(line)
    size = sum(p.stat().st_size for p in r.shards if p.exists())
    lines.append(f"dataset {r.out}: {len(r.shards)} shard file(s), {human_bytes(size)}")
    if r.interrupted:
        lines.append("rerun the same command with --resume to finish it")
    else:
        lines.append(f"next: m2r info {r.out}")
    return "\n".join(lines)
