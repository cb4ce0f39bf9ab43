"""Studies: a whole experiment grid in one YAML file, run, resumed and reported by ``m2r study``.

A study file names datasets (``m2r collect`` settings), encoders (``m2r pretrain`` settings and a dataset)
and run grids (``m2r finetune`` settings, with axes and overrides), and the report it makes
(docs/studies.md). Modules: :mod:`~m2r.study.spec` (the file, resolved into jobs), :mod:`~m2r.study.jobs`
(a job's identity, folder and state), :mod:`~m2r.study.execute` (one job, run by its stage's command),
:mod:`~m2r.study.backends` (a local process pool, or Ray), :mod:`~m2r.study.progress` (the plan table and
estimates), :mod:`~m2r.study.runner` (``run`` and ``status``), :mod:`~m2r.study.report` (the report).
"""

from __future__ import annotations

from m2r.study.jobs import Job, State, job_state
from m2r.study.spec import ReportSpec, Study, StudyError, load_study

__all__ = ["Job", "ReportSpec", "State", "Study", "StudyError", "job_state", "load_study"]
