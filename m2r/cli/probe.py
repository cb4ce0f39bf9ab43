"""``m2r probe``: a linear (ridge) probe from frozen encoder features to the privileged state.

    m2r probe --encoder data/pretrain/edge/encoder.pt --data data/edge.h5
    m2r probe --encoder data/pretrain/edge/encoder.pt --data data/edge.h5 --random-init   # baseline
    m2r probe --encoder data/pretrain/edge/encoder.pt --data data/edge.h5 --test-data data/edge_policy.h5
                                      # fitted on data/edge.h5, scored on the states a policy visits

Prints R² per state field on held-out episodes and their mean, which leaves out the fields the
env marks as held fixed by the task or wrapped angles (``--all-fields`` keeps them);
``--out FILE.json`` also writes them, ``--out FOLDER`` writes ``FOLDER/probe.json`` and the options,
``FOLDER/config.yaml`` (what a study's probe job holds).
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from m2r.cli.flags import add_settings_flags
from m2r.probe_settings import PROBE_FILE, ProbeSettings, stack_label


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """One flag per field of :class:`ProbeSettings`."""
    add_settings_flags(parser, ProbeSettings)


def run(args: argparse.Namespace) -> int:
    import torch

    from m2r.atomic import atomic_write_text
    from m2r.checkpoint import load_encoder, pretraining_metadata, pretraining_split
    from m2r.config import save_effective_config
    from m2r.data import read_info
    from m2r.nn import MultimodalEncoder
    from m2r.probe import DEFAULT_ALPHAS, DEFAULT_SPLIT, probe_encoder
    from m2r.runtime import configure_torch

    args = ProbeSettings.from_args(args)  # the command's settings, by the names of its flags
    configure_torch(args.threads)
    encoder = load_encoder(args.encoder, freeze=True, allow_pickle=args.trust_pickle)
    # score on the episodes the encoder was never trained on: its own pretraining split by default
    split = pretraining_split(args.encoder) or DEFAULT_SPLIT
    if args.val_fraction is None:
        args.val_fraction = split["val_fraction"]
    if args.seed is None:
        args.seed = split["seed"]
    if args.random_init:
        torch.manual_seed(args.init_seed)
        encoder = MultimodalEncoder.from_config(encoder.config()).eval().requires_grad_(False)
    result = probe_encoder(
        encoder,
        args.data,
        val_fraction=args.val_fraction,
        seed=args.seed,
        alphas=tuple(args.alphas or DEFAULT_ALPHAS),
        batch_size=args.batch_size,
        device=args.device,
        all_fields=args.all_fields,
        feature_stack=args.feature_stack,
        test_data=args.test_data,
    )
    label = "random init" if args.random_init else args.encoder
    label += stack_label(args.feature_stack)
    print(
        f"linear probe of {label}: {result.n_train} train / {result.n_test} held-out frames "
        + (f"(all of {args.test_data}; " if args.test_data else "(")
        + f"split val_fraction={args.val_fraction:g}, seed={args.seed}), α={result.alpha:g}"
    )
    width = max(len(f) for f in result.fields)
    for name, r2, std in zip(result.fields, result.r2, result.std):
        why = result.unscored.get(name)
        note = f"   not in the mean: {why}" if why else ""
        print(f"  {name:<{width}}  R² {'n/a' if math.isnan(r2) else f'{r2:.3f}'}   held-out std {std:.3g}{note}")
    print(f"  {'mean':<{width}}  R² {result.mean_r2:.3f} (negatives as 0: {result.mean_r2_clipped:.3f})")
    if result.unscored:
        print(f"  {'all fields':<{width}}  R² {result.mean_r2_all:.3f}")
    if args.out:
        meta = {} if args.random_init else pretraining_metadata(args.encoder)  # a random encoder had none
        payload = {
            "encoder": args.encoder,
            "data": args.data,
            "test_data": args.test_data,
            "env_id": read_info(args.data).env_id,
            "random_init": args.random_init,
            "init_seed": args.init_seed if args.random_init else None,
            "split": {"val_fraction": args.val_fraction, "seed": args.seed},
            "feature_stack": args.feature_stack,
            # what the random-init baseline shares with the encoder: each modality's network
            "architecture": {
                name: {k: c[k] for k in ("architecture", "in_channels", "image_size", "features_dim")}
                for name, c in encoder.config()["modalities"].items()
            },
            # the encoder's own pretraining (its steps and validation metrics), when it is an m2r export
            "pretraining": {k: meta[k] for k in ("global_step", "initial", "final") if k in meta},
            **result.as_dict(),
        }
        text = json.dumps(payload, indent=2, allow_nan=True) + "\n"
        if args.out.endswith(".json"):
            atomic_write_text(args.out, text)
        else:
            Path(args.out).mkdir(parents=True, exist_ok=True)
            save_effective_config(args.saved(), args.out)
            atomic_write_text(Path(args.out) / PROBE_FILE, text)
    return 0
