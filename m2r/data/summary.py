"""What ``m2r info`` reports about a dataset: counts, modalities, returns, size and compression."""

from __future__ import annotations

from typing import Any

import h5py
import numpy as np

from m2r.data.format import STEP_KEYS
from m2r.data.reader import DatasetInfo, Spec, open_h5


def human_bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB"):
        if abs(n) < 1024 or unit == "TiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    return f"{n:.1f} TiB"


def human_seconds(s: float) -> str:
    s = round(s)
    if s < 60:
        return f"{s}s"
    m, s = divmod(s, 60)
    if m < 60:
        return f"{m}m{s:02d}s"
    h, m = divmod(m, 60)
    return f"{h}h{m:02d}m"


def _stats(values: list[float]) -> dict[str, float] | None:
    if not values:
        return None
    a = np.asarray(values, dtype=np.float64)
    return {"mean": float(a.mean()), "std": float(a.std()), "min": float(a.min()), "max": float(a.max())}


def _filter(ds: h5py.Dataset) -> str:
    if ds.compression is None:
        return "none"
    return f"{ds.compression}-{ds.compression_opts}" if ds.compression_opts is not None else ds.compression


def summarize(spec: Spec | DatasetInfo) -> dict[str, Any]:
    """A JSON-able summary of a dataset (what ``m2r info --json`` prints)."""
    info = spec if isinstance(spec, DatasetInfo) else DatasetInfo.open(spec)
    keys = {f"observations/{k}": k for k in info.observation_space.spaces} | {k: k for k in STEP_KEYS}
    stored = dict.fromkeys(keys, 0)
    raw = dict.fromkeys(keys, 0)
    filters: dict[str, set[str]] = {k: set() for k in keys}
    successes: list[bool] = []
    for shard in info.shards:
        with open_h5(shard.path) as f:
            for ep in shard.episodes:
                g = f[ep.name]
                if "success" in g.attrs:
                    successes.append(bool(g.attrs["success"]))
                for k in keys:
                    ds = g[k]
                    stored[k] += ds.id.get_storage_size()
                    raw[k] += ds.size * ds.dtype.itemsize
                    filters[k].add(_filter(ds))
    frames, steps = info.num_frames, info.num_steps
    modalities = {}
    for k, s in info.observation_space.spaces.items():
        key = f"observations/{k}"
        modalities[k] = {
            "shape": list(s.shape),
            "dtype": str(s.dtype),
            "compression": ",".join(sorted(filters[key])) or "-",
            "bytes_per_frame": stored[key] / frames if frames else 0.0,
            "ratio": raw[key] / stored[key] if stored[key] else None,
        }
    disk = sum(p.stat().st_size for p in info.paths)
    raw_total, stored_total = sum(raw.values()), sum(stored.values())
    collectors = [s.meta.collector for s in info.shards]
    return {
        "paths": [str(p) for p in info.paths],
        "env_id": info.env_id,
        "env_kwargs": info.env_kwargs,
        "episodes": len(info.episodes),
        "steps": steps,
        "frames": frames,
        "incomplete": [f"{p}:{name}" for p, name in info.incomplete],
        "repaired": [str(s.path) for s in info.shards if s.repaired],
        "being_written": {str(s.path): s.live_writer for s in info.shards if s.live_writer},
        "length": _stats([e.length for e in info.episodes]),
        "return": _stats([e.episode_return for e in info.episodes]),
        "success_rate": float(np.mean(successes)) if successes else None,
        "observations": modalities,
        "state_names": info.state_names,
        "action_space": {"shape": list(info.action_space.shape or ()), "dtype": str(info.action_space.dtype)},
        "size_on_disk": disk,
        "raw_bytes": raw_total,
        "compression_ratio": raw_total / stored_total if stored_total else None,
        "policies": sorted({str(c.get("policy")) for c in collectors}),
        "seeds": sorted({c.get("seed") for c in collectors if c.get("seed") is not None}),
        "m2r_versions": sorted({s.meta.m2r_version for s in info.shards}),
        "format_version": info.meta.format_version,
    }


def format_summary(s: dict[str, Any]) -> str:
    """The human-readable ``m2r info`` text."""
    paths = s["paths"]
    lines = [f"dataset    {paths[0] if len(paths) == 1 else f'{len(paths)} shards: {paths[0]} ... {paths[-1]}'}"]
    kwargs = ", ".join(f"{k}={v}" for k, v in s["env_kwargs"].items())
    lines.append(f"env        {s['env_id']}" + (f" ({kwargs})" if kwargs else ""))
    lines.append(f"episodes   {s['episodes']} complete, {s['steps']} steps, {s['frames']} frames")
    if s["length"]:
        ln = s["length"]
        lines.append(f"length     mean {ln['mean']:.1f}, min {ln['min']:.0f}, max {ln['max']:.0f}")
    if s["return"]:
        r = s["return"]
        lines.append(f"return     {r['mean']:.3f} ± {r['std']:.3f} (min {r['min']:.3f}, max {r['max']:.3f})")
    if s["success_rate"] is not None:
        lines.append(f"success    {100 * s['success_rate']:.1f}%")
    lines.append("observations")
    for k, m in s["observations"].items():
        shape = "(" + ", ".join(map(str, m["shape"])) + ("," if len(m["shape"]) == 1 else "") + ")"
        ratio = f"{m['ratio']:.1f}x" if m["ratio"] else "-"
        lines.append(
            f"  {k:<10} {shape:<14} {m['dtype']:<8} {m['compression']:<7} "
            f"{human_bytes(m['bytes_per_frame'])}/frame  ratio {ratio}"
        )
    if s["state_names"]:
        lines.append(f"  state fields: {', '.join(s['state_names'])}")
    a = s["action_space"]
    lines.append(f"actions    ({', '.join(map(str, a['shape']))}{',' if len(a['shape']) == 1 else ''}) {a['dtype']}")
    ratio = f"{s['compression_ratio']:.1f}x" if s["compression_ratio"] else "-"
    lines.append(
        f"size       {human_bytes(s['size_on_disk'])} on disk, {human_bytes(s['raw_bytes'])} raw, compression {ratio}"
    )
    lines.append(
        f"collected  policy {', '.join(s['policies'])}; seed {', '.join(map(str, s['seeds'])) or '-'}; "
        f"m2r {', '.join(s['m2r_versions'])}; format v{s['format_version']}"
    )
    if s["incomplete"]:
        lines.append(
            f"incomplete {len(s['incomplete'])} episode(s) not counted: {', '.join(s['incomplete'][:5])}"
            + (" ..." if len(s["incomplete"]) > 5 else "")
        )
    else:
        lines.append("incomplete none")
    if s["repaired"]:
        lines.append(f"repaired   rolled back a killed collector's unfinished write in {', '.join(s['repaired'])}")
    for path, pid in s["being_written"].items():
        lines.append(f"note       {path} is being written right now (pid {pid}); counts are a snapshot")
    return "\n".join(lines)
