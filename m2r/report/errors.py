"""The error of the report: run folders that cannot be reported."""

from __future__ import annotations


class ReportError(ValueError):
    """Run folders that cannot be reported: none found, malformed files, mixed-up runs."""
