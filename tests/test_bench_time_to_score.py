"""``m2r bench rl --time-to-score``: env steps and wall clock to a score, from run folders' eval.csv."""

from __future__ import annotations

import json
from pathlib import Path

import yaml

from m2r.bench.time_to_score import seed_time, time_to_score_table
from m2r.cli import main
from m2r.scores import reference_returns

ENV = "m2r/EdgeFollow-v0"


def _run(root: Path, name: str, seed: int, obs_mode: str, scores: list[float], clocks: list[float]) -> Path:
    zero, expert = reference_returns(ENV)
    run = root / name
    run.mkdir(parents=True)
    cfg = {"env": ENV, "algo": "sac", "mode": "scratch", "obs_mode": obs_mode, "seed": seed}
    (run / "config.yaml").write_text(yaml.safe_dump(cfg))
    lines = ["timesteps,mean_return,std_return,mean_length,success_rate,score,wall_clock"]
    for i, (s, c) in enumerate(zip(scores, clocks)):
        lines.append(f"{i * 5000},{zero + s * (expert - zero)},0,200,0,{s},{c}")
    (run / "eval.csv").write_text("\n".join(lines) + "\n")
    (run / "status.json").write_text(json.dumps({"state": "done", "timesteps": 5000 * (len(scores) - 1)}))
    return run


def test_time_to_score_per_seed_and_mean(tmp_path, capsys) -> None:
    _run(tmp_path, "a", 0, "visuotactile", [-1.0, 0.5, 0.85, 0.7], [0, 60, 120, 180])
    _run(tmp_path, "b", 1, "visuotactile", [-1.0, 0.81, 0.9, 0.95], [0, 90, 150, 200])
    _run(tmp_path, "c", 0, "state", [-1.0, 0.2, 0.4, 0.6], [0, 10, 20, 30])
    first = seed_time(tmp_path / "a", 0, 0.8)
    assert (first.seed, first.steps, first.wall_clock, first.searched_to) == (0, 10_000, 120.0, 15_000)
    _, rows = time_to_score_table([tmp_path], 0.8)
    by_label = {r[1]: r for r in rows}
    pixel = by_label["**SAC** (best pixel)"]
    assert pixel[2:5] == ["2/2", "7.5k", f"{(120 + 90) / 2 / 60:.1f} min"]  # seeds at 10k and 5k
    assert by_label["SAC-state"][2:5] == ["0/1", "—", "—"] and "not by 15k" in by_label["SAC-state"][5]
    assert main(["bench", "rl", "--time-to-score", "0.8", "--runs", str(tmp_path)]) == 0
    assert "| EdgeFollow-v0 | **SAC** (best pixel) | 2/2 | 7.5k |" in capsys.readouterr().out
