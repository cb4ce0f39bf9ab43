"""The study file: reading it, checking it against the stages' options, and resolving it into jobs.

A study file (YAML) names ``datasets`` (``m2r collect`` options), ``encoders`` (``m2r pretrain`` options and
``dataset: <name>``, or a list of names), ``runs`` grids (``m2r finetune`` options; the axes ``env``,
``algo``, ``mode``, ``obs_mode``, ``encoder``, ``seed`` and ``steps`` may be lists, one value per cell;
``overrides`` set options of the cells they ``match``; ``encoder: <name>`` names an encoder) and ``probes``
grids (``m2r probe`` options; ``encoder: <name>``, ``dataset: <name>`` (default: the encoder's),
``test_dataset: <name>`` (``m2r probe --test-data``) and ``init_seed`` may be lists), the ``report`` it
makes, and the folder it writes to (``out``, relative to the file; docs/studies.md). A dataset's
``policy: {run: <grid>, seed: 0}`` plays that run's final policy (``study: FILE`` for another study's run).
Each entry may start from a preset (``config: rl/edge_follow_sac.yaml``). Options are checked with the
stage's own parser (the command line's types and choices), so anything a flag sets can be set here.
"""

from __future__ import annotations

import argparse
import dataclasses
import difflib
import itertools
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from m2r.study.errors import StudyError, check_name
from m2r.study.jobs import STAGES, Job, Needed, digest
from m2r.study.options import find_preset, stage_options, typed_value
from m2r.study.report_spec import ReportSpec, parse_reports

SECTIONS = {"datasets": "collect", "encoders": "pretrain", "runs": "finetune", "probes": "probe"}
TOP_KEYS = ("name", "description", "out", "threads", *SECTIONS, "report")
AXES = ("env", "algo", "mode", "obs_mode", "encoder", "seed", "steps")  # run grid keys that may be lists
PROBE_AXES = ("encoder", "dataset", "test_dataset", "init_seed")  # probe grid keys that may be lists
# Options the study sets itself: a preset's are dropped, the study file's are refused.
OWNED = {
    "collect": ("out", "resume", "overwrite"),
    "pretrain": ("out", "resume", "overwrite", "data"),
    "finetune": ("out", "runs_dir", "resume", "overwrite"),
    "probe": ("out", "data"),
}
DEFAULT_OUT = Path("data") / "studies"


@dataclass
class Study:
    """A study file resolved: its jobs in dependency order (datasets, encoders, runs, probes) and its reports."""

    name: str
    file: Path
    out: Path
    threads: int
    jobs: list[Job]
    reports: list[ReportSpec] = field(default_factory=list)
    # the stage parsers it was resolved with (those of m2r.cli): a summary resolves the studies it names with them
    parsers: Mapping[str, argparse.ArgumentParser] = field(default_factory=dict, repr=False, compare=False)
    # every job of the file when ``jobs`` is a selection of them (``--only``): their timings estimate the rest
    every_job: tuple[Job, ...] = field(default=(), repr=False, compare=False)

    def job(self, folder: str) -> Job:
        return next(j for j in self.jobs if j.folder == folder)

    @property
    def timed_jobs(self) -> Sequence[Job]:
        """The jobs whose measured rates estimate what is left: every job of the file, selected or not."""
        return self.every_job or self.jobs


def load_study(
    path: str | os.PathLike,
    parsers: Mapping[str, argparse.ArgumentParser],
    out: str | os.PathLike | None = None,
    _loading: frozenset[Path] = frozenset(),
) -> Study:
    """Read and resolve a study file; ``parsers``: the ``m2r collect``, ``pretrain`` and ``finetune`` parsers
    (their options, types and choices are what the file may set). ``out``: the study folder (default: the
    file's ``out``, relative to the file's folder, else ``data/studies/<name>``). Raises :class:`StudyError`
    naming the file, the entry and the key."""
    import yaml

    file = Path(path)
    try:
        data = yaml.safe_load(file.read_text())
    except FileNotFoundError:
        raise StudyError(f"{file}: no such study file") from None
    except (OSError, yaml.YAMLError) as err:
        raise StudyError(f"{file}: not readable as YAML: {' '.join(str(err).split())}") from None
    if not isinstance(data, dict):
        raise StudyError(f"{file}: expected a mapping with datasets, encoders, runs and report")
    unknown = sorted(set(map(str, data)) - set(TOP_KEYS))
    if unknown:
        raise StudyError(f"{file}: unknown key(s) {', '.join(unknown)}; a study file has {', '.join(TOP_KEYS)}")
    missing = sorted(set(STAGES) - set(parsers))
    if missing:
        raise ValueError(f"load_study needs the parsers of {', '.join(missing)}")
    name = str(data.get("name") or file.stem)
    check_name(name, f"{file}: name")
    threads = data.get("threads", 1)
    if isinstance(threads, bool) or not isinstance(threads, int) or threads < 1:
        raise StudyError(f"{file}: threads={threads!r}: expected a whole number of torch threads per job >= 1")
    folder = _out(data.get("out"), out, name, file)
    sections = {key: _section(data, key, file) for key in SECTIONS}
    home = _out(data.get("out"), None, name, file)  # the file's own folder: the jobs' names do not depend on --out
    resolver = _Resolver(file, parsers, threads, sections, folder, home, _loading)
    for name_ in sections["datasets"]:
        resolver.dataset(name_)
    for name_ in sections["encoders"]:
        resolver.encoder(name_)
    for grid in sections["runs"]:
        resolver.grid(grid)
    jobs = resolver.jobs + resolver.probes(sections["probes"])
    reports = parse_reports(data.get("report"), resolver.grid_steps, file, resolver.probe_grids)
    if not jobs and not any(r.studies for r in reports):
        raise StudyError(f"{file}: no jobs: give datasets, encoders, runs or probes (or a summary of other studies)")
    return Study(name, file, folder, threads, jobs, reports, parsers)


def _out(value: Any, given: str | os.PathLike | None, name: str, file: Path) -> Path:
    """The study folder: ``given`` (``--out``), else the file's ``out`` (relative to the file's folder), else
    ``data/studies/<name>``."""
    if given is not None:
        return Path(given)
    if value is None:
        return DEFAULT_OUT / name
    if not isinstance(value, str) or not value.strip():
        raise StudyError(f"{file}: out={value!r}: expected a folder, relative to the study file's folder")
    return file.parent / value


def _section(data: Mapping[str, Any], key: str, file: Path) -> dict[str, dict[str, Any]]:
    section = data.get(key) or {}
    if not isinstance(section, dict):
        raise StudyError(f"{file}: {key} must be a mapping of name: settings, got {type(section).__name__}")
    for name, value in section.items():
        check_name(str(name), f"{file}: {key}")
        if not isinstance(value, dict):
            raise StudyError(f"{file}: {key} '{name}' must be a mapping of option: value, got {type(value).__name__}")
    return {str(k): dict(v) for k, v in section.items()}


class _Resolver:
    """Turns the study file's entries into jobs, checking every option with its stage's parser."""

    def __init__(
        self,
        file: Path,
        parsers: Mapping[str, argparse.ArgumentParser],
        threads: int,
        sections: Mapping[str, dict[str, dict[str, Any]]],
        out: Path,
        home: Path,
        loading: frozenset[Path],
    ) -> None:
        self.file, self.parsers, self.threads, self.sections = file, parsers, threads, sections
        self.out, self.home = out, home
        self.loading = loading | {file.resolve()}  # the study files being resolved (one naming another's run)
        self.others: dict[Path, Study] = {}  # the other study files its datasets name runs of, each resolved once
        self.actions = {stage: stage_options(parsers[stage]) for stage in STAGES}
        self.jobs: list[Job] = []  # datasets, encoders and runs, each after the jobs it needs
        self.dataset_jobs: dict[str, Job] = {}
        self.encoder_jobs: dict[str, Job] = {}
        self.grid_steps: dict[str, list[int]] = {}
        self.grid_jobs: dict[str, list[Job]] = {}
        self.probe_grids: list[str] = []
        self.resolving: list[str] = []  # the entries being resolved, outermost first (a cycle's path)

    # -- options ---------------------------------------------------------------------------------
    def _check_keys(self, stage: str, keys: Any, where: str, extra: tuple[str, ...] = ()) -> None:
        known = self.actions[stage]
        for key in keys:
            if key in extra:
                continue
            if key in OWNED[stage]:
                raise StudyError(f"{where}: {key} is set by the study (each job gets its own folder), not in the file")
            if key not in known:
                close = difflib.get_close_matches(key, [*known, *extra], n=2)
                hint = f" (did you mean {' or '.join(close)}?)" if close else ""
                raise StudyError(f"{where}: unknown m2r {stage} option {key!r}{hint}")

    def _preset(self, stage: str, value: Any, where: str) -> dict[str, Any]:
        """A preset's options, less those the study sets itself."""
        from m2r.config import ConfigError, load_yaml
        from m2r.settings import upgrade_keys

        if value is None:
            return {}
        path = find_preset(str(value), self.file, stage)
        try:
            values = upgrade_keys(load_yaml(path))
        except ConfigError as err:
            raise StudyError(f"{where}: {err}") from None
        unknown = sorted(set(values) - set(self.actions[stage]) - set(OWNED[stage]))
        if unknown:
            raise StudyError(f"{where}: preset {value}: unknown m2r {stage} option(s) {', '.join(unknown)}")
        return {k: v for k, v in values.items() if k not in OWNED[stage]}

    def _options(self, stage: str, values: Mapping[str, Any], where: str) -> dict[str, Any]:
        """Every option of the stage: its default, or the value given (converted and checked)."""
        actions = self.actions[stage]
        options = {dest: action.default for dest, action in actions.items() if dest not in OWNED[stage]}
        for key, value in values.items():
            options[key] = typed_value(actions[key], value, where) if key in actions else value
        return options

    def _defaults(self, stage: str) -> dict[str, Any]:
        return {dest: action.default for dest, action in self.actions[stage].items()}

    # -- entries, each resolved once, when first named ----------------------------------------------
    def dataset(self, name: Any, key: str = "dataset", where: str = "") -> Job:
        """The collect job of the study's dataset ``name``."""
        return self._resolved("datasets", name, where, key)

    def encoder(self, name: Any, where: str = "") -> Job:
        """The pretrain job of the study's encoder ``name``."""
        return self._resolved("encoders", name, where, "encoder")

    def grid(self, grid: Any, where: str = "") -> list[Job]:
        """The finetune jobs of the study's run grid ``grid``, one per cell."""
        return self._resolved("runs", grid, where, "run")

    def _resolved(self, kind: str, name: Any, where: str, key: str) -> Any:
        """The job(s) of entry ``name`` of section ``kind``, resolved (and added to :attr:`jobs`, after those
        they need) when first named; an error when the file has no such entry, or when it would need itself."""
        done: dict[str, Any] = {"datasets": self.dataset_jobs, "encoders": self.encoder_jobs,
                                "runs": self.grid_jobs}[kind]  # fmt: skip
        if isinstance(name, str) and name in done:
            return done[name]
        if not isinstance(name, str) or name not in self.sections[kind]:
            known = ", ".join(self.sections[kind]) or "none"
            what = "run grids" if kind == "runs" else kind
            raise StudyError(f"{where or self.file}: {key} {name!r} is not one of the study's {what} ({known})")
        entry = f"{kind}/{name}"
        if entry in self.resolving:
            cycle = " -> ".join([*self.resolving[self.resolving.index(entry) :], entry])
            raise StudyError(f"{self.file}: {cycle}: each needs the next, so none can run first")
        self.resolving.append(entry)
        made = {"datasets": self._dataset, "encoders": self._encoder, "runs": self._grid}[kind](
            name, self.sections[kind][name]
        )
        self.resolving.pop()
        done[name] = made
        self.jobs += made if isinstance(made, list) else [made]
        return made

    def _dataset(self, name: str, spec: dict[str, Any]) -> Job:
        where = f"{self.file}: dataset '{name}'"
        given = {k.replace("-", "_"): v for k, v in spec.items() if k != "config"}
        deps: tuple[str, ...] = ()
        needed: tuple[Needed, ...] = ()
        played = None  # the path of another study's run's policy from this study's folder
        if isinstance(given.get("policy"), dict):  # the final policy of a run of this study (or of another)
            given["policy"], played, deps, needed = self._run_policy(given["policy"], f"{where}: policy")
        self._check_keys("collect", given, where)
        values = {**self._preset("collect", spec.get("config"), where), **given}
        values.setdefault("no_progress", True)
        options = self._options("collect", values, where)
        if not options.get("env"):
            raise StudyError(f"{where}: needs env (the task to collect from)")
        job = self._job("collect", f"datasets/{name}", options, deps, name, where, int(options["workers"]))
        if played is not None:  # named by the path from the file's own folder, run with the one from --out's
            job = dataclasses.replace(job, options={**job.options, "policy": played})
        return dataclasses.replace(job, needed=needed)

    def _run_policy(
        self, ref: dict[str, Any], where: str
    ) -> tuple[str, str | None, tuple[str, ...], tuple[Needed, ...]]:
        """``policy: {run: GRID, <option>: <value>, ...}``: the model.zip of the one cell of run grid GRID with
        those options (``study: FILE``, relative to this file: a grid of that study; it must be done first), as
        a path relative to this study's folder (for another study's: from the file's own folder, and from the
        folder it runs in), the job of this study it needs, or the other study's run."""
        ref = {k.replace("-", "_"): v for k, v in ref.items()}
        grid, other = ref.pop("run", None), ref.pop("study", None)
        if not isinstance(grid, str):
            raise StudyError(f"{where}: expected {{run: <run grid>, <option>: <value> ...}} naming one run, got "
                             f"run={grid!r}")  # fmt: skip
        self._check_keys("finetune", ref, where)
        if other is None:
            cells = self.grid(grid, where)
        else:
            study = self._other_study(other, where)
            cells = [j for j in study.jobs if j.stage == "finetune" and j.group == grid]
            if not cells:
                known = ", ".join(sorted({j.group for j in study.jobs if j.stage == "finetune"})) or "none"
                raise StudyError(f"{where}: run {grid!r} is not one of {study.file}'s run grids ({known})")
        chosen = [j for j in cells if _matches(ref, j.options)]
        if len(chosen) != 1:
            found = "none of" if not chosen else f"{len(chosen)} of"
            raise StudyError(f"{where}: {found} grid {grid}'s {len(cells)} run(s) match {ref or '{}'}; give the "
                             "options (seed: 0, ...) that pick one")  # fmt: skip
        from m2r.run_folder import MODEL_FILE

        model = f"{chosen[0].folder}/{MODEL_FILE}"
        if other is None:
            return model, None, (chosen[0].folder,), ()
        path = study.out.absolute() / model
        from_home, from_out = (os.path.relpath(path, folder.absolute()) for folder in (self.home, self.out))
        return from_home, from_out, (), (Needed(study.file, study.out, chosen[0]),)

    def _other_study(self, value: Any, where: str) -> Study:
        """The study file ``value`` (relative to this file's folder) resolved with the same parsers."""
        if not isinstance(value, str) or not value.strip():
            raise StudyError(f"{where}: study={value!r}: expected a study file, relative to this file's folder")
        path = self.file.parent / value
        if path.resolve() in self.loading:
            raise StudyError(f"{where}: study {value} is this study, or one that names a run of it")
        if path.resolve() not in self.others:
            self.others[path.resolve()] = load_study(path, self.parsers, _loading=self.loading)
        return self.others[path.resolve()]

    def _encoder(self, name: str, spec: dict[str, Any]) -> Job:
        where = f"{self.file}: encoder '{name}'"
        given = {k.replace("-", "_"): v for k, v in spec.items() if k not in ("config", "dataset")}
        self._check_keys("pretrain", given, where)
        names = spec.get("dataset")
        names = names if isinstance(names, list) and names else [names]
        deps = tuple(self._dataset_folder(d, "dataset", where) for d in names)
        if len(set(names)) < len(names):
            raise StudyError(f"{where}: dataset names {', '.join(names)}: each dataset once")
        values = {**self._preset("pretrain", spec.get("config"), where), **given}
        values.setdefault("threads", self.threads)
        values.setdefault("progress_bar", False)
        values["data"] = deps[0] if len(deps) == 1 else list(deps)  # several: m2r pretrain --data A B
        options = self._options("pretrain", values, where)
        return self._job("pretrain", f"encoders/{name}", options, deps, name, where, int(options["threads"] or 1))

    def _grid(self, grid: str, spec: dict[str, Any]) -> list[Job]:
        where = f"{self.file}: runs '{grid}'"
        spec = {k.replace("-", "_"): v for k, v in spec.items()}
        overrides = spec.pop("overrides", None) or []
        if not isinstance(overrides, list) or not all(isinstance(o, dict) and "match" in o for o in overrides):
            raise StudyError(f"{where}: overrides must be a list of mappings, each with a match: {{option: value}}")
        preset = self._preset("finetune", spec.pop("config", None), where)
        self._check_keys("finetune", spec, where)
        axes = {k: v for k, v in spec.items() if k in AXES and isinstance(v, list)}
        for key, values in axes.items():
            if not values:
                raise StudyError(f"{where}: {key}: an empty list makes no cells")
        shared = {k: v for k, v in spec.items() if k not in axes}
        for i, override in enumerate(overrides):
            here = f"{where}: overrides[{i}]"
            if not isinstance(override["match"], dict) or not override["match"]:
                raise StudyError(f"{here}: match must be a mapping of option: value (or a list of values)")
            self._check_keys("finetune", override["match"], here)
            self._check_keys("finetune", {k for k in override if k != "match"}, here)
        used = [False] * len(overrides)
        jobs, slots = [], {}
        for combo in itertools.product(*axes.values()):
            cell = dict(zip(axes, combo))
            label = ", ".join(f"{k}={v}" for k, v in cell.items())
            here = f"{where} ({label})" if label else where
            values = {**preset, **shared, **cell}
            for i, override in enumerate(overrides):
                if _matches(override["match"], values):
                    used[i] = True
                    values.update({k: v for k, v in override.items() if k != "match"})
            job = self._run_job(grid, values, here, len(axes.get("encoder", ())) > 1)
            if job.slot in slots:
                raise StudyError(
                    f"{here}: the same run as {slots[job.slot]} (both would be {job.slot}); make the cells "
                    "differ in an axis, or give one a variant"
                )
            slots[job.slot] = here
            jobs.append(job)
        for i, override in enumerate(overrides):
            if not used[i]:
                raise StudyError(f"{where}: overrides[{i}] matches no cell (match {override['match']})")
        self.grid_steps[grid] = sorted({j.total for j in jobs})
        return jobs

    def probes(self, section: dict[str, dict[str, Any]]) -> list[Job]:
        jobs: list[Job] = []
        first: dict[str, int] = {}  # each probe's index in jobs, by its digest
        for grid, spec in section.items():
            where = f"{self.file}: probes '{grid}'"
            spec = {k.replace("-", "_"): v for k, v in spec.items()}
            values = {**self._preset("probe", spec.pop("config", None), where), **spec}
            self._check_keys("probe", values, where, extra=("dataset", "test_dataset"))
            if not values.get("encoder"):
                raise StudyError(f"{where}: needs encoder (one of the study's encoders, or a list of them)")
            axes = {k: v if isinstance(v, list) else [v] for k, v in values.items() if k in PROBE_AXES}
            for key, options in axes.items():
                if not options:
                    raise StudyError(f"{where}: {key}: an empty list makes no probes")
            shared = {k: v for k, v in values.items() if k not in axes}
            several = {k for k, v in axes.items() if len(v) > 1}
            for combo in itertools.product(*axes.values()):
                cell = dict(zip(axes, combo))
                label = ", ".join(f"{k}={v}" for k, v in cell.items() if k in several)
                job = self._probe_job(grid, {**shared, **cell}, f"{where} ({label})" if label else where)
                if job.digest in first:  # the same probe in another grid (a shared baseline): run once
                    i = first[job.digest]
                    jobs[i] = dataclasses.replace(jobs[i], also=tuple(dict.fromkeys((*jobs[i].also, grid))))
                else:
                    first[job.digest] = len(jobs)
                    jobs.append(job)
            self.probe_grids.append(grid)
        return jobs

    def _probe_job(self, grid: str, values: dict[str, Any], where: str) -> Job:
        encoder, dataset = values.pop("encoder"), values.pop("dataset", None)
        test_dataset = values.pop("test_dataset", None)
        job = self.encoder(encoder, where)
        # the encoder's own (first) dataset unless one is named
        data = job.deps[0] if dataset is None else self._dataset_folder(dataset, "dataset", where)
        values.setdefault("threads", self.threads)
        values.update(encoder=f"{job.folder}/encoder.pt", data=data)
        if test_dataset is not None:  # m2r probe --test-data: scored on every episode of that dataset
            values["test_data"] = self._dataset_folder(test_dataset, "test_dataset", where)
        options = self._options("probe", values, where)
        name = encoder + (f"__{dataset}" if dataset is not None else "")
        name += f"__on_{test_dataset}" if test_dataset is not None else ""
        name += f".random{options['init_seed']}" if options["random_init"] else ""
        deps = tuple(dict.fromkeys((job.folder, data, *([values["test_data"]] if test_dataset is not None else []))))
        return self._job("probe", f"probes/{grid}/{name}", options, deps, grid, where, int(options["threads"] or 1))

    def _dataset_folder(self, name: Any, key: str, where: str) -> str:
        """The folder of the study's dataset ``name``; an error naming the ones there are otherwise."""
        return self.dataset(name, key, where).folder

    def _run_job(self, grid: str, values: dict[str, Any], where: str, name_encoder: bool) -> Job:
        from m2r.report import fmt_steps
        from m2r.rl.algorithms import algorithm
        from m2r.rl.settings import FinetuneSettings
        from m2r.run_folder import default_run_dir

        encoder = values.pop("encoder", None)
        deps: tuple[str, ...] = ()
        if encoder is not None:
            deps = (self.encoder(encoder, where).folder,)
            values["encoder"] = f"{deps[0]}/encoder.pt"
        values.setdefault("threads", self.threads)
        options = self._options("finetune", values, where)
        for key in ("env", "algo"):
            if not options.get(key):
                raise StudyError(f"{where}: needs {key}")
        if options["mode"] is None:
            options["mode"] = algorithm(options["algo"]).default_mode(options.get("encoder"))
        try:  # β and τ as the run will record them (the algorithm family's where unset)
            resolved = FinetuneSettings.from_config({k: v for k, v in options.items() if k != "runs_dir"}).resolved()
        except (ValueError, TypeError) as err:
            raise StudyError(f"{where}: {err}") from None
        options = {k: v for k, v in resolved.config().items() if k not in OWNED["finetune"]}
        base = default_run_dir({**options, "runs_dir": ""}).name
        name = f"{base}__{fmt_steps(int(options['steps']))}" + (f"__{encoder}" if name_encoder and encoder else "")
        cpus = max(int(options["threads"] or 1), int(options["n_envs"]) if options["subproc"] else 1)
        return self._job("finetune", f"runs/{grid}/{name}", options, deps, grid, where, cpus)

    def _job(self, stage: str, slot: str, options: dict[str, Any], deps: tuple[str, ...], group: str, where: str,
             cpus: int) -> Job:  # fmt: skip
        from m2r.study.jobs import EXECUTION

        identity = {k: v for k, v in options.items() if k not in EXECUTION[stage]}
        key = digest(stage, identity, self._defaults(stage))
        return Job(stage, slot, key, options, deps, group, where, max(1, cpus))


def _matches(match: Mapping[str, Any], values: Mapping[str, Any]) -> bool:
    """A cell matches when each option of ``match`` has that value (or one of a list of values)."""
    for key, wanted in match.items():
        value = values.get(key)
        if isinstance(wanted, list) and not isinstance(value, list):
            if value not in wanted:
                return False
        elif value != wanted:
            return False
    return True
