"""Logging for pipeline jobs: every script writes to its rule's `log:` file and to stderr.

Scripts call `setup(snakemake.log[0], job=snakemake)`: the job then also gets its provenance record
(exomuscle.core.provenance) when it ends successfully. `setup(log_file)` alone, as the CLI calls it, only logs.
"""
from __future__ import annotations

import logging
import sys
from pathlib import Path


def setup(log_file: str | None, level: int = logging.INFO, *, job=None) -> None:
    handlers: list[logging.Handler] = [logging.StreamHandler(sys.stderr)]
    if log_file:
        Path(log_file).parent.mkdir(parents=True, exist_ok=True)
        handlers.append(logging.FileHandler(log_file, mode="w"))
    logging.basicConfig(level=level, format="%(asctime)s %(levelname)s %(name)s: %(message)s",
                        handlers=handlers, force=True)
    logging.captureWarnings(True)
    sys.excepthook = _log_uncaught
    if job is not None:
        from exomuscle.core import provenance

        provenance.begin(job)


def _log_uncaught(kind, value, traceback) -> None:
    """An error that ends a job goes to its log file too, with its traceback, not only to the terminal; the job
    gets no provenance record."""
    from exomuscle.core import provenance

    provenance.job_failed()
    logging.getLogger("exomuscle").critical("the job failed", exc_info=(kind, value, traceback))
