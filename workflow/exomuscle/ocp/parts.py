"""The declared parts an optimal control problem is assembled from (the engine reads nothing else).

A `Problem` is a list of parts, each declaring some of:
- variable blocks: states (at the mesh nodes and the collocation points, with the block that holds their time
  derivative), algebraic variables (at the collocation points) and controls (at every control column), each
  with its labels, bounds, initial guess, scaling and the columns it writes to CSV and .sto; and parameters,
  time-invariant decision variables (one value for the whole motion: a spring's stiffness the sizing chooses),
  which every collocation point sees;
- objective terms: (name, weight parameter, integrand at one collocation point), integrated by the quadrature;
  optionally with the Newton model IPOPT should use for the term's second derivatives; and rate terms, which
  couple neighbouring control samples (a control's rate of change, squared and summed over time);
- dynamics contributions: generalised forces on the model's coordinates, either *required* by the motion
  (inverse dynamics of the arm, a device's own inertia and gravity projected on the arm) or *applied* to it
  (joint torques, the muscles' Dᵀ F, motor torques through a Jacobian); the engine imposes
  Σ required − Σ applied = 0 at every collocation point;
- path constraints with their bounds, at every collocation point;
- responses: functions of a solution that go into stats.json and the responses tables;
- constants: named values the NLP takes as parameters beside the weights, fixed during a solve and changed between
  solves without a rebuild (a bushing's stiffness, stepped down by continuation).
A new actuator is one more part: a control block, a term and an applied contribution, without editing the
transcription.
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import casadi as ca
import numpy as np

REQUIRED, APPLIED = "required", "applied"


@dataclass(frozen=True)
class Block:
    """A block of decision variables, in physical units; the NLP sees value / scale.

    `initial(sample)` gives the initial guess from the task data sampled at the block's times (a dict of
    arrays (times, k) as TaskData.at returns, with "time"), shape (times, size). `columns` and `sto_columns`
    name each component in the CSV and .sto outputs (None: not written)."""

    name: str
    labels: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    initial: Callable[[Mapping[str, np.ndarray]], np.ndarray]
    scale: float | np.ndarray = 1.0
    columns: tuple[str, ...] | None = None
    sto_columns: tuple[str, ...] | None = None

    def __post_init__(self):
        n = len(self.labels)
        for what in ("lower", "upper"):
            value = np.broadcast_to(np.asarray(getattr(self, what), float), (n,)).copy()
            object.__setattr__(self, what, value)
        object.__setattr__(self, "scale", np.broadcast_to(np.asarray(self.scale, float), (n,)).copy())
        if np.any(self.lower > self.upper):
            raise ValueError(f"block {self.name}: a lower bound exceeds its upper bound")
        if np.any(self.scale <= 0):
            raise ValueError(f"block {self.name}: scales must be positive")
        for what in ("columns", "sto_columns"):
            names = getattr(self, what)
            if names is not None and len(names) != n:
                raise ValueError(f"block {self.name}: {len(names)} {what} for {n} components")

    @property
    def size(self) -> int:
        return len(self.labels)

    @property
    def scaled(self) -> bool:
        return bool(np.any(self.scale != 1.0))


@dataclass(frozen=True)
class StateBlock(Block):
    """A state: continuous across intervals; `derivative` names the block (state or algebraic) that holds its
    time derivative at the collocation points, so the collocation equations stay linear."""

    derivative: str = ""


@dataclass(frozen=True)
class AlgebraicBlock(Block):
    """Variables at the collocation points only (e.g. the accelerations of implicit dynamics)."""


@dataclass(frozen=True)
class ControlBlock(Block):
    """Variables at every control column: every collocation point, or one per interval."""


@dataclass(frozen=True)
class ParameterBlock(Block):
    """Time-invariant decision variables: one value over the whole motion, seen by every collocation point (the
    sizing's spring stiffness, rest angle and gas-spring force). `initial(sample)` is called with the task data at
    the first node and returns shape (1, size)."""


@dataclass(frozen=True)
class NewtonModel:
    """What IPOPT's Newton model takes for a term's second derivatives: `hessian(point)`, a (size, size)
    matrix in `block`'s variables, replaces the term's whole Hessian (gradient and constraints stay exact, so
    the optimality conditions do not change, only IPOPT's steps)."""

    block: str
    hessian: Callable[["Point"], ca.SX]


@dataclass(frozen=True)
class Term:
    """One objective term: weight · ∫ integrand dt (Radau quadrature over the collocation points)."""

    name: str
    weight: str
    integrand: Callable[["Point"], ca.SX]
    newton_model: NewtonModel | None = None


@dataclass(frozen=True)
class RateTerm:
    """weight · Σ_k Σ_i ((u_{i,k+1} − u_{i,k}) / scale_i)² / (t_{k+1} − t_k) over the time-ordered columns of the
    control block `block` (RadauGrid.control_times), ≈ weight · ∫ |u̇ / scale|² dt. Quadratic in the controls with
    a constant Hessian that couples neighbouring columns, so the transcription adds it beside the point terms.
    `default`: the weight's value when a solve is given none (a design table names only the study's weights);
    with `relative_to` (another term's weight) it is a factor instead, and the weight is default · that weight,
    so the term keeps its share of the objective when a calibration moves the other weight.
    `order` 2 takes the second difference instead, weight · Σ_k Σ_i ((v_{i,k} − v_{i,k−1}) / scale_i)² · Δt̄_k with
    v the first differences over Δt: the same units, as strong on controls that alternate between neighbouring
    samples (four times as strong), and weaker by (ω Δt)² on a smooth change of frequency ω, so it removes the
    grid's alternation without lagging the motion's fast reversals."""

    name: str
    weight: str
    block: str
    scale: float | np.ndarray = 1.0
    default: float = 0.0
    relative_to: str | None = None
    order: int = 1

    def __post_init__(self):
        if self.order not in (1, 2):
            raise ValueError(f"rate term {self.name}: order {self.order!r} is not 1 or 2")

    def default_weight(self, weights: Mapping[str, float]) -> float | None:
        """The weight's value when a solve leaves it out (None: the weight it follows is missing too)."""
        if self.relative_to is None:
            return float(self.default)
        if self.relative_to not in weights:
            return None
        return float(self.default) * float(weights[self.relative_to])


@dataclass(frozen=True)
class Dynamics:
    """A generalised force on the problem's coordinates, required by the motion or applied to it."""

    name: str
    kind: str
    force: Callable[["Point"], ca.SX]

    def __post_init__(self):
        if self.kind not in (REQUIRED, APPLIED):
            raise ValueError(f"dynamics {self.name}: kind {self.kind!r} is not {REQUIRED!r} or {APPLIED!r}")


@dataclass(frozen=True)
class PathConstraint:
    """lower <= expression(point) <= upper at every collocation point."""

    name: str
    expression: Callable[["Point"], ca.SX]
    lower: np.ndarray
    upper: np.ndarray


@dataclass(frozen=True)
class Constant:
    """A value every collocation point sees that is not a decision variable: an NLP parameter, so solves may change
    it without rebuilding or recompiling the problem (OCP.solve's `constants`); `default` when a solve names none."""

    name: str
    default: np.ndarray

    def __post_init__(self):
        value = np.atleast_1d(np.asarray(self.default, float)).ravel().copy()
        if value.size == 0 or not np.all(np.isfinite(value)):
            raise ValueError(f"constant {self.name}: its default must be finite values, got {self.default!r}")
        object.__setattr__(self, "default", value)

    @property
    def size(self) -> int:
        return self.default.size


@dataclass(frozen=True)
class Part:
    """What one component (a model, an actuator, a device) adds to a problem."""

    name: str
    states: tuple[StateBlock, ...] = ()
    algebraic: tuple[AlgebraicBlock, ...] = ()
    controls: tuple[ControlBlock, ...] = ()
    parameters: tuple[ParameterBlock, ...] = ()
    terms: tuple[Term, ...] = ()
    rate_terms: tuple[RateTerm, ...] = ()
    dynamics: tuple[Dynamics, ...] = ()
    constraints: tuple[PathConstraint, ...] = ()
    responses: tuple[Callable[[Any], dict], ...] = ()
    constants: tuple[Constant, ...] = ()


@dataclass(frozen=True)
class Problem:
    """A named composition of parts on a set of generalised coordinates.

    `ipopt`: the composition's IPOPT defaults (below the user's settings); `optimise`: the C compiler's
    optimisation level per point function ("hess", "jac", ...; -O0 otherwise); `info`: what stats.json records
    of the composition (model, cost, ...); `context`: the object that declared the parts, for figures and
    stage code that need more than the declarations (e.g. the muscle geometry)."""

    name: str
    coordinates: tuple[str, ...]
    parts: tuple[Part, ...]
    ipopt: Mapping[str, Any] = field(default_factory=dict)
    optimise: Mapping[str, str] = field(default_factory=dict)
    info: Mapping[str, Any] = field(default_factory=dict)
    context: Any = None

    def __post_init__(self):
        names = [b.name for b in self.states + self.algebraic + self.controls + self.parameters]
        _unique(names, "block")
        _unique([t.name for t in self.objective_terms], "term")
        _unique([t.weight for t in self.objective_terms], "weight")
        controls = {b.name: b for b in self.controls}
        for t in self.rate_terms:
            if t.block not in controls:
                raise ValueError(f"rate term {t.name}: {t.block!r} is not a control block")
            if np.any(np.broadcast_to(np.asarray(t.scale, float), (controls[t.block].size,)) <= 0):
                raise ValueError(f"rate term {t.name}: scales must be positive")
        _unique([p.name for p in self.parts], "part")
        _unique([c.name for c in self.constants], "constant")
        for s in self.states:
            if s.derivative not in names:
                raise ValueError(f"state {s.name}: its derivative block {s.derivative!r} is not declared")
            target = self.block(s.derivative)
            if target.size != s.size or isinstance(target, (ControlBlock, ParameterBlock)):
                raise ValueError(f"state {s.name}: derivative block {s.derivative!r} must be a state or algebraic "
                                 f"block of size {s.size}")
        if not any(d.kind == REQUIRED for d in self.dynamics):
            raise ValueError(f"problem {self.name}: no dynamics contribution is required by the motion")

    def _all(self, kind: str) -> tuple:
        return tuple(x for p in self.parts for x in getattr(p, kind))

    @property
    def states(self) -> tuple[StateBlock, ...]:
        return self._all("states")

    @property
    def algebraic(self) -> tuple[AlgebraicBlock, ...]:
        return self._all("algebraic")

    @property
    def controls(self) -> tuple[ControlBlock, ...]:
        return self._all("controls")

    @property
    def parameters(self) -> tuple[ParameterBlock, ...]:
        return self._all("parameters")

    @property
    def terms(self) -> tuple[Term, ...]:
        return self._all("terms")

    @property
    def rate_terms(self) -> tuple[RateTerm, ...]:
        return self._all("rate_terms")

    @property
    def objective_terms(self) -> tuple[Term | RateTerm, ...]:
        """Every term of the objective: the point terms, then the rate terms (the NLP's parameter order)."""
        return self.terms + self.rate_terms

    def weight_defaults(self, weights: Mapping[str, float]) -> dict[str, float]:
        """The weights a solve may leave out (the rate terms'), with their values given the named `weights`."""
        values = {t.weight: t.default_weight(weights) for t in self.rate_terms}
        return {k: v for k, v in values.items() if v is not None}

    @property
    def dynamics(self) -> tuple[Dynamics, ...]:
        return self._all("dynamics")

    @property
    def constraints(self) -> tuple[PathConstraint, ...]:
        return self._all("constraints")

    @property
    def responses(self) -> tuple[Callable, ...]:
        return self._all("responses")

    @property
    def constants(self) -> tuple[Constant, ...]:
        """The constants, in the order they follow the weights in the NLP's parameter vector."""
        return self._all("constants")

    @property
    def weights(self) -> tuple[str, ...]:
        """The weight parameters, in the order of the NLP's parameter vector."""
        return tuple(t.weight for t in self.objective_terms)

    def block(self, name: str) -> Block:
        for b in self.states + self.algebraic + self.controls + self.parameters:
            if b.name == name:
                return b
        raise KeyError(f"problem {self.name} has no block {name!r}")

    def with_part(self, part: Part, name: str | None = None, **changes) -> "Problem":
        """This problem with one more part (a device, an actuator), under a new name if given."""
        return replace(self, parts=self.parts + (part,), name=name or self.name, **changes)


class Point:
    """One collocation point as the parts see it: its variables by block name, the task data sampled there by
    channel, and its quadrature weight. Channels are created when a part first asks for them, so the point
    functions take only the data they use."""

    def __init__(self, variables: Mapping[str, ca.SX], channel_sizes: Mapping[str, int], weight: ca.SX,
                 constant_sizes: Mapping[str, int] | None = None):
        self._variables = variables
        self._channels = _OnDemand("task data channel", "data", channel_sizes)
        self._constants = _OnDemand("constant", "constant", constant_sizes or {})
        self.weight = weight

    def __getitem__(self, block: str) -> ca.SX:
        if block not in self._variables:
            raise KeyError(f"no block {block!r} at the collocation point; blocks: {sorted(self._variables)}")
        return self._variables[block]

    def data(self, channel: str) -> ca.SX:
        """The task data `channel` (q, qd, qdd, tau, gravity) interpolated at this point."""
        return self._channels.symbol(channel)

    @property
    def channels(self) -> dict[str, ca.SX]:
        """The channels asked for so far, in the order they were first asked for."""
        return dict(self._channels.asked)

    def constant(self, name: str) -> ca.SX:
        """The problem's constant `name` (a Part's `constants`), the same at every point."""
        return self._constants.symbol(name)

    @property
    def constants(self) -> dict[str, ca.SX]:
        """The constants asked for so far, in the order they were first asked for."""
        return dict(self._constants.asked)


class _OnDemand:
    """Symbols of declared sizes, created when first asked for (so a point function takes only the inputs its parts
    use); an undeclared name is a KeyError listing the declared ones."""

    def __init__(self, what: str, prefix: str, sizes: Mapping[str, int]):
        self.what, self.prefix, self.sizes = what, prefix, dict(sizes)
        self.asked: dict[str, ca.SX] = {}

    def symbol(self, name: str) -> ca.SX:
        if name not in self.sizes:
            raise KeyError(f"no {self.what} {name!r}; {self.what}s: {sorted(self.sizes)}")
        if name not in self.asked:
            self.asked[name] = ca.SX.sym(f"{self.prefix}_{name}", self.sizes[name])
        return self.asked[name]


def _unique(names: list[str], what: str) -> None:
    seen = [n for i, n in enumerate(names) if n in names[:i]]
    if seen:
        raise ValueError(f"{what} names must be unique: {sorted(set(seen))} declared twice")
