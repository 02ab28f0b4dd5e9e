"""The registry of design tables the OCP stage solves: which stage declares each design, and its size.

A design is one table of weights (results/ocp/<study>/<task>/<variant>/<design>/design.csv) that the OCP rules
solve in batches. The rules must know how many points it has to plan the batches, so each stage declares its
designs here, in its rules file, with a function of (config, variant, design name) that gives their size:

    DESIGNS.register("study_weights", lambda config, variant, design: 1, "rule ocp_study_design: ...")
    DESIGNS.register(r"rsm-it\\d+", points_of_iteration, "rule rsm_design: ...", pattern=True)

Most sizes follow from the config alone; a design whose size depends on its table (the ratio search's, which
leaves out the points earlier iterations solved) reads it through its rule's checkpoint, and may declare that
it can be empty. The OCP rules ask `DESIGNS.points(design, config, variant)`. A design nobody declared is an
error that names it and every registered one, instead of a silent guess.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable

PointCount = Callable[[dict, str, str], int]  # (config, variant, design) -> number of points the design solves


class UnknownDesignError(LookupError):
    """A design no stage registered (or one that several registered designs match)."""


@dataclass(frozen=True)
class Design:
    """One registered design: its name (or the regular expression its names match), its size and its source."""

    name: str
    points: PointCount
    source: str  # where its design.csv comes from (the rule that writes it)
    pattern: bool = False
    may_be_empty: bool = False  # a design whose points may all be solved already (0 to solve)

    def matches(self, design: str) -> bool:
        return bool(re.fullmatch(self.name, design)) if self.pattern else design == self.name

    def __str__(self) -> str:
        return f"{self.name} ({self.source})"


class DesignRegistry:
    """The designs the stages declared, looked up by the `design` wildcard of the OCP rules."""

    def __init__(self) -> None:
        self._designs: list[Design] = []

    def register(self, name: str, points: PointCount, source: str, pattern: bool = False,
                 may_be_empty: bool = False) -> Design:
        """Declare a design `name` (a regular expression matched in full when `pattern`), whose number of points
        `points(config, variant, design)` gives, and say where its table comes from (`source`, one line)."""
        if not name or not source.strip():
            raise ValueError("a design needs a name and a one-line description of where its table comes from")
        if not callable(points):
            raise TypeError(f"design {name!r}: points must be a function of (config, variant, design)")
        if pattern:
            re.compile(name)  # a malformed expression is an error here, not at the first lookup
        for d in self._designs:
            if d.name == name:
                raise ValueError(f"design {name!r} is already registered: {d}")
            # a name and a pattern that matches it would make the lookup ambiguous
            if (not pattern and d.matches(name)) or (pattern and not d.pattern and re.fullmatch(name, d.name)):
                raise ValueError(f"design {name!r} overlaps the registered design {d}")
        design = Design(name, points, source.strip(), pattern, may_be_empty)
        self._designs.append(design)
        return design

    def lookup(self, design: str) -> Design:
        """The registered design `design` is (exactly one must match)."""
        found = [d for d in self._designs if d.matches(design)]
        if not found:
            raise UnknownDesignError(f"unknown design {design!r}: no stage registered it; registered designs: "
                           f"{self.describe() or 'none'}")
        if len(found) > 1:
            raise UnknownDesignError(f"design {design!r} matches several registered designs: "
                           f"{'; '.join(str(d) for d in found)}")
        return found[0]

    def points(self, design: str, config: dict, variant: str) -> int:
        """Number of points `design` solves for `variant`."""
        found = self.lookup(design)
        n = found.points(config, variant, design)
        least = 0 if found.may_be_empty else 1
        if not isinstance(n, int) or isinstance(n, bool) or n < least:
            raise ValueError(f"design {design!r} ({variant}): {n!r} points; a design solves at least {least}")
        return n

    def names(self) -> list[str]:
        return [d.name for d in self._designs]

    def describe(self) -> str:
        """Every registered design with its source, on one line."""
        return "; ".join(str(d) for d in self._designs)

    def __contains__(self, design: str) -> bool:
        return any(d.matches(design) for d in self._designs)

    def __len__(self) -> int:
        return len(self._designs)
