"""``m2r bench pretrain``: pretraining throughput and where a step's time goes.

    m2r bench pretrain --data data/edge.h5 --batch-size 128 --steps 20

1. Reading: samples/s of the training DataLoader from HDF5 (lazy per-frame reads) and from RAM
   (``FrameDataset(cache=True)``).
2. One M2CURL step, split into data (batch from RAM, host→device, two augmented views), forward
   (both encoders, heads, L_MM) and backward (backward, optimizer step, EMA), for each device
   (CPU; CUDA where present), CPU thread count and conv memory format (contiguous / channels-last).
"""

from __future__ import annotations

import argparse
import itertools
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import torch

from m2r.settings import StageSettings, option


def _ints(value: str) -> list[int]:
    return [int(v) for v in value.split(",") if v]


@dataclass(kw_only=True)
class PretrainBenchSettings(StageSettings):
    """Everything ``m2r bench pretrain`` takes (see its ``--help``)."""

    STAGE = "bench pretrain"

    data: str = option(required=True, help="an m2r HDF5 dataset (e.g. from m2r collect)")
    modalities: list[str] = option(["visual", "tactile"])
    batch_size: int = option(128)
    steps: int = option(20, help="timed steps (and batches read) per row")
    warmup: int = option(3, help="untimed steps before each row")
    threads: list[int] | None = option(None, type=_ints, help="CPU thread counts, e.g. 1,2 (default: 1 and all)")
    devices: list[str] | None = option(None, help="cpu and/or cuda (default: cpu, plus cuda if present)")
    num_workers: int = option(0, help="DataLoader workers for the reading rows")
    architecture: str = option("nature")
    features_dim: int = option(512)
    hidden_dim: int = option(2048)
    proj_dim: int = option(128)
    out: str | None = option(None, help="also write the tables as Markdown to this file")


SETTINGS = PretrainBenchSettings  # m2r bench pretrain's flags: one per field (m2r.cli.bench)


def _sync(device: torch.device) -> None:
    if device.type == "cuda":
        torch.cuda.synchronize(device)


def _timed(fn: Callable[[], Any], device: torch.device) -> tuple[Any, float]:
    _sync(device)
    t = time.perf_counter()
    out = fn()
    _sync(device)
    return out, time.perf_counter() - t


def reading_rate(dataset: Any, batch_size: int, batches: int, workers: int) -> float:
    """Samples/s of a shuffled DataLoader over ``dataset`` (after one untimed batch)."""
    from torch.utils.data import DataLoader

    from m2r.pretrain.datamodule import EpochShuffleSampler

    loader = DataLoader(
        dataset,
        batch_size=batch_size,
        sampler=EpochShuffleSampler(len(dataset)),
        drop_last=True,
        num_workers=workers,
    )
    it = itertools.cycle(loader) if len(loader) < batches + 1 else iter(loader)
    next(it)
    t = time.perf_counter()
    for _ in range(batches):
        next(it)
    return batches * batch_size / (time.perf_counter() - t)


def step_split(
    model: Any,
    batches: Iterator[dict[str, torch.Tensor]],
    device: torch.device,
    steps: int,
    warmup: int,
    memory_format: torch.memory_format = torch.channels_last,
) -> dict[str, float]:
    """Mean ms per step of data / forward / backward for one M2CURL model on one device.

    The views are laid out in ``memory_format`` (the crop of uint8 HWC frames is channels-last as
    it comes; ``torch.contiguous_format`` pays a copy in the data phase).
    """
    from m2r.augment import RandomCrop

    aug = RandomCrop(model.encoder.modalities, padding=4)
    opt = torch.optim.AdamW(model.online_parameters(), lr=1e-4)
    g = torch.Generator().manual_seed(0)
    totals = {"data": 0.0, "forward": 0.0, "backward": 0.0}
    for i in range(warmup + steps):

        def data() -> tuple[dict, dict]:
            batch = {k: v.to(device, non_blocking=True) for k, v in next(batches).items()}
            views = aug(batch, g), aug(batch, g)
            return tuple({k: x.contiguous(memory_format=memory_format) for k, x in v.items()} for v in views)

        (v1, v2), t_data = _timed(data, device)
        out, t_fwd = _timed(lambda v1=v1, v2=v2: model.loss(v1, v2), device)

        def backward(out: dict = out) -> None:
            opt.zero_grad(set_to_none=True)
            out["total"].backward()
            opt.step()
            model.momentum_update()

        _, t_bwd = _timed(backward, device)
        if i >= warmup:
            totals["data"] += t_data
            totals["forward"] += t_fwd
            totals["backward"] += t_bwd
    return {k: 1000 * v / steps for k, v in totals.items()}


def run(args: argparse.Namespace) -> int:
    args = PretrainBenchSettings.from_args(args)  # the benchmark's settings, by the names of its flags
    from torch.utils.data import DataLoader

    from m2r.bench.common import machine, markdown_table
    from m2r.data import FrameDataset
    from m2r.nn import M2CURL, MultimodalEncoder
    from m2r.pretrain.datamodule import image_spec
    from m2r.runtime import configure_torch, default_threads
    from m2r.settings import M2CURLSettings

    keys = tuple(args.modalities)
    configure_torch()
    hdf5 = FrameDataset(args.data, keys=keys)
    ram = FrameDataset(args.data, keys=keys, cache=True)
    bs = min(args.batch_size, len(ram))
    gpu = f", GPU {torch.cuda.get_device_name()}" if torch.cuda.is_available() else ""
    head = (
        f"Machine: {machine()}{gpu}  \nData: {args.data} ({len(ram)} frames, {', '.join(keys)}), "
        f"batch {bs}, {args.steps} timed steps per row, model {args.architecture} "
        f"features {args.features_dim}, heads {args.hidden_dim}->{args.proj_dim}"
    )
    print(head)
    reading = [
        (name, args.num_workers, reading_rate(ds, bs, args.steps, args.num_workers))
        for name, ds in (("HDF5", hdf5), ("RAM", ram))
    ]
    t_read = markdown_table(["source", "DataLoader workers", "samples/s"], reading)
    print("\n" + t_read)

    spec = image_spec(ram, keys)
    devices = args.devices or ["cpu", *(["cuda"] if torch.cuda.is_available() else [])]
    threads = args.threads or sorted({1, default_threads()})
    loader = DataLoader(ram, batch_size=bs, shuffle=True, drop_last=True)
    batches = itertools.cycle(list(itertools.islice(loader, args.steps + args.warmup)))
    rows = []
    for dev_name in devices:
        device = torch.device(dev_name)
        for n_threads in threads if device.type == "cpu" else [default_threads()]:
            configure_torch(n_threads)
            for fmt, fmt_name in ((torch.contiguous_format, "contiguous"), (torch.channels_last, "channels-last")):
                torch.manual_seed(0)
                encoder = MultimodalEncoder.build(spec, args.features_dim, args.architecture)
                model = M2CURL(encoder, M2CURLSettings(proj_dim=args.proj_dim, hidden_dim=args.hidden_dim))
                model = model.to(device).to(memory_format=fmt)
                ms = step_split(model, batches, device, args.steps, args.warmup, fmt)
                step = sum(ms.values())
                rows.append(
                    (dev_name, n_threads, fmt_name, ms["data"], ms["forward"], ms["backward"], step, 1000 * bs / step)
                )
    configure_torch()
    header = ["device", "threads", "memory format", "data ms", "forward ms", "backward ms", "step ms", "samples/s"]
    t_step = markdown_table(header, rows)
    print("\n" + t_step)
    if args.out:
        from m2r.atomic import atomic_write_text

        atomic_write_text(args.out, f"{head}\n\n{t_read}\n\n{t_step}\n")
    return 0
