"""The dynamic sizing's trials (Table 5.1) as a design read from the config's `exo.sizing.trials`.

A trial names the motors it mounts (motor slot -> catalogue model; a slot left out has no motor) and the springs it
mounts (their stiffness, rest angle and force free in the OCP), or derives them from an earlier trial, its `basis`:
- `select: springs` (the study's S1): the basis trial's optimal springs, one set for every task, chosen by
  selection.select_springs, fixed;
- `select: motors` (S2): the basis trial's springs as it used them, and each motor slot's smallest catalogue model
  that carries the basis trial's demand (selection.select_motors).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

SELECTIONS = ("none", "springs", "motors")


@dataclass(frozen=True)
class Trial:
    name: str
    motors: Mapping[str, str] = field(default_factory=dict)
    springs: tuple[str, ...] = ()
    select: str = "none"
    basis: str | None = None

    @property
    def derived(self) -> bool:
        return self.select != "none"


def trials_from_config(cfg: Mapping, motor_slots: tuple[str, ...], spring_names: tuple[str, ...],
                       catalogue: Mapping) -> dict[str, Trial]:
    """The design, checked: every motor slot, spring, catalogue model and basis named must exist, a derived
    trial's basis must come before it and mount motors (and, for `springs`, springs)."""
    if not cfg:
        raise ValueError("exo.sizing.trials is empty: the sizing needs at least one trial")
    trials: dict[str, Trial] = {}
    for name, t in cfg.items():
        where = f"exo.sizing.trials.{name}"
        unknown = set(t) - {"motors", "springs", "select", "basis"}
        if unknown:
            raise KeyError(f"{where}: unknown keys {sorted(unknown)}; known: motors, springs, select, basis")
        select = t.get("select", "none")
        if select not in SELECTIONS:
            raise ValueError(f"{where}.select: {select!r} is not one of {SELECTIONS}")
        basis = t.get("basis")
        if select != "none":
            if basis not in trials:
                raise ValueError(f"{where}.basis: {basis!r} is not a trial listed before {name!r}")
            if t.get("motors") or t.get("springs"):
                raise ValueError(f"{where}: a derived trial (select: {select}) takes its motors and springs from "
                                 f"its basis {basis!r}; give neither")
            base = trials[basis]
            if not base.motors:
                raise ValueError(f"{where}: its basis {basis!r} mounts no motor")
            if select == "springs" and not base.springs:
                raise ValueError(f"{where}: its basis {basis!r} mounts no spring to select")
            trials[name] = Trial(name, dict(base.motors), base.springs, select, basis)
            continue
        if basis is not None:
            raise ValueError(f"{where}.basis: only a derived trial (select: springs or motors) has a basis")
        motors = dict(t.get("motors") or {})
        for slot, model in motors.items():
            if slot not in motor_slots:
                raise KeyError(f"{where}.motors: no motor slot {slot!r}; slots: {list(motor_slots)}")
            if model not in catalogue:
                raise KeyError(f"{where}.motors.{slot}: {model!r} is not in the motor catalogue "
                               f"({sorted(catalogue)})")
        springs = tuple(t.get("springs") or ())
        for s in springs:
            if s not in spring_names:
                raise KeyError(f"{where}.springs: no spring {s!r}; springs: {list(spring_names)}")
        trials[name] = Trial(name, motors, springs)
    return trials
