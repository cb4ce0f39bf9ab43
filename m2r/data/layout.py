"""Where a collection writes: one file, or a folder with one shard file per worker and machine."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

from m2r.config import CONFIG_FILE
from m2r.data.format import CollectError
from m2r.data.reader import SHARD_SUFFIXES

SHARD_NAME = re.compile(r"^shard-\d{3,}-w\d{2,}\.h5$")  # Layout.shard's names


@dataclass(frozen=True)
class Layout:
    """Where a collection writes: one file, or a folder with ``shard-<i>-w<w>.h5`` per worker."""

    out: Path
    shard_index: int = 0
    single_file: bool = False

    @classmethod
    def of(cls, out: str | os.PathLike, workers: int, shard_index: int, num_shards: int) -> Layout:
        out = Path(out)
        if out.suffix in SHARD_SUFFIXES:
            if workers != 1 or num_shards != 1:
                raise CollectError(
                    f"--out {out} is one file; with --workers {workers} / --num-shards {num_shards} "
                    f"give a folder (e.g. --out {out.with_suffix('')}) to hold one shard per worker"
                )
            return cls(out, 0, True)
        return cls(out, shard_index, False)

    def shard(self, worker: int) -> Path:
        return self.out if self.single_file else self.out / f"shard-{self.shard_index:03d}-w{worker:02d}.h5"

    def existing(self) -> list[Path]:
        """This machine's shard files already on disk."""
        if self.single_file:
            return [self.out] if self.out.exists() else []
        if not self.out.is_dir():
            return []
        return sorted(self.out.glob(f"shard-{self.shard_index:03d}-w*.h5"))

    def stale_temporaries(self) -> list[Path]:
        """Half-created shards (``create_shard``'s temporary files) of this machine."""
        folder = self.out.parent if self.single_file else self.out
        pattern = f".{self.out.name}.*.tmp" if self.single_file else f".shard-{self.shard_index:03d}-w*.h5.*.tmp"
        return sorted(folder.glob(pattern)) if folder.is_dir() else []

    def foreign_files(self) -> list[Path]:
        """``.h5`` files in a shard folder that no collection named: readers would take them as shards."""
        if self.single_file or not self.out.is_dir():
            return []
        return sorted(p for p in self.out.iterdir() if p.suffix in SHARD_SUFFIXES and not SHARD_NAME.match(p.name))

    def config_path(self) -> Path:
        if self.single_file:
            return self.out.with_suffix(".config.yaml")
        return self.out / (CONFIG_FILE if self.shard_index == 0 else f"config-shard-{self.shard_index:03d}.yaml")


def check_out(layout: Layout) -> None:
    """An output that is what its name says and holds nothing a reader would mistake for this dataset."""
    if layout.single_file and layout.out.is_dir():
        raise CollectError(
            f"--out {layout.out} is a folder; a name ending in {'/'.join(SHARD_SUFFIXES)} is one dataset file"
        )
    if not layout.single_file and layout.out.exists() and not layout.out.is_dir():
        raise CollectError(f"--out {layout.out} exists and is not a folder")
    foreign = layout.foreign_files()
    if foreign:
        names = ", ".join(p.name for p in foreign[:5]) + (", ..." if len(foreign) > 5 else "")
        raise CollectError(
            f"--out {layout.out} holds .h5 files that are not shards of a collection ({names}); readers take "
            "every .h5 file of a folder as part of its dataset: collect into another folder"
        )
