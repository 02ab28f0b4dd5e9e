"""The `exomuscle` command line (`exomuscle solve`, `exomuscle rsm-fit`, `exomuscle provenance`)."""
from exomuscle.cli.main import main

__all__ = ["main"]
