"""``m2r export RUN --out DIR``: an encoder as a shareable folder (config.json, model.safetensors, README.md).

``RUN`` is a pretraining run folder (its ``encoder.pt``), a finetune run folder (the encoder inside its
``model.zip``: fine-tuned, or trained jointly), or any file ``m2r.load_encoder`` reads. The model card
is generated from what the run folder holds: the data, the steps, the probe and retrieval numbers and
the command that made it.

    m2r export data/quickstart/pretrain --out data/encoders/edge-follow
    python -c "import m2r; print(m2r.load_encoder('data/encoders/edge-follow'))"
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path
from typing import Any


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("run", type=Path, help="pretraining or finetune run folder, or an encoder file")
    parser.add_argument("--out", type=Path, required=True, help="the encoder folder to write")
    parser.add_argument("--overwrite", action="store_true", help="replace an existing encoder folder")


def outputs(args: argparse.Namespace) -> list[Path]:
    return [args.out]


def _read(path: Path) -> dict[str, Any]:
    import yaml

    try:
        text = path.read_text()
        data = json.loads(text) if path.suffix == ".json" else yaml.safe_load(text)
    except (OSError, ValueError, yaml.YAMLError):
        return {}
    return data if isinstance(data, dict) else {}


def _command(stage: str, config: dict[str, Any]) -> str:
    """The ``m2r`` command with the options of ``config`` that differ from the stage's defaults."""
    if stage == "pretrain":
        from m2r.pretrain.settings import PretrainSettings as Settings
    else:
        from m2r.rl.settings import FinetuneSettings as Settings
    defaults = {
        f.name: f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
        for f in dataclasses.fields(Settings)
    }
    parts = [f"m2r {stage}"]
    for key, value in sorted(config.items()):
        if (key in defaults and defaults[key] == value) or key in ("resume", "overwrite"):
            continue
        flag = "--" + key.replace("_", "-")
        if isinstance(value, bool):
            parts.append(flag if value else f"--no-{key.replace('_', '-')}")
        elif isinstance(value, list):
            parts.append(f"{flag} {' '.join(map(str, value))}")
        elif value is not None:
            parts.append(f"{flag} {value}")
    return " ".join(parts)


LOSS_KEYS = ("lambda_vv", "lambda_tt", "lambda_vt", "lambda_tv", "temperature", "momentum", "beta")


def _source(run: Path) -> tuple[Path, str]:
    """The file to load the encoder from, and the kind of run it comes from."""
    from m2r.run_folder import ENCODER_FILE, MODEL_FILE

    if run.is_file():
        return run, "file"
    if (run / MODEL_FILE).is_file():
        return run / MODEL_FILE, "finetune"
    if (run / ENCODER_FILE).is_file():
        return run / ENCODER_FILE, "pretrain"
    from m2r.errors import InputError

    raise InputError(f"{run}: expected a run folder with {ENCODER_FILE} (m2r pretrain) or {MODEL_FILE} "
                     f"(m2r finetune), or an encoder file; found neither")  # fmt: skip


def run_info(run: Path, kind: str) -> dict[str, Any]:
    """What config.json and the model card say about where the encoder comes from."""
    config = _read(run / "config.yaml") if kind != "file" else {}
    info: dict[str, Any] = {"loss": {k: config[k] for k in LOSS_KEYS if k in config}}
    if kind == "pretrain":
        summary, probe = _read(run / "summary.json"), _read(run / "probe.json")
        final = summary.get("final") or {}
        info["training"] = {"stage": "pretrain", "data": config.get("data"), "steps": summary.get("global_step"),
                            "command": _command("pretrain", config)}  # fmt: skip
        info["metrics"] = {
            f"held-out {k.split('/')[-1].replace('_', ' ')}": v for k, v in final.items() if "retrieval" in k
        }
        if isinstance(probe.get("mean_r2"), (int, float)):
            info["metrics"]["linear probe R² (mean)"] = probe["mean_r2"]
        info["kind"] = "M2CURL" if any(config.get(k, 1.0) for k in LOSS_KEYS[:4]) else "no contrastive term"
    elif kind == "finetune":
        status = _read(run / "status.json")
        info["training"] = {"stage": "finetune", "env": config.get("env"), "steps": status.get("timesteps"),
                            "data": f"{config.get('algo')} ({config.get('mode')}) on {config.get('env')}",
                            "command": _command("finetune", config)}  # fmt: skip
        from m2r.run_folder import EVAL_FILE, read_eval_csv

        rows = read_eval_csv(run / EVAL_FILE) if (run / EVAL_FILE).is_file() else []
        if rows and rows[-1].get("score") is not None:
            info["metrics"] = {"last evaluation, expert-normalised score": rows[-1]["score"]}
        info["kind"] = f"{config.get('algo')} ({config.get('mode')})"
    return info


def run(args: argparse.Namespace) -> int:
    from m2r.checkpoint import load_encoder
    from m2r.errors import InputError
    from m2r.export import save_pretrained

    if args.out.exists() and any(args.out.iterdir()) and not args.overwrite:
        raise InputError(f"--out {args.out} exists and is not empty; pass --overwrite to replace it")
    source, kind = _source(args.run)
    encoder = load_encoder(source)
    out = save_pretrained(encoder, args.out, run_info(args.run, kind))
    print(f"wrote {out}/ (config.json, model.safetensors, README.md) from {source}")
    print(f"load it with: m2r.load_encoder({str(out)!r})")
    return 0
