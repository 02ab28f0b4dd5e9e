"""A one-coordinate pendulum with three straight-line muscles, whose static-optimisation answer is known by hand.

The arm turns about ground's z axis (pin at the origin; q = 0 along +x), its centre of mass at (l, 0, 0); gravity
-y, so holding it needs τ = I_O q̈ + m g l cos q. A straight path from a ground point P to a body point B
(B_g = R(q) b in ground) has moment arm d = -dL/dq = ẑ · (B_g × (P - B_g)) / |P - B_g|. Two flexors pass above
the pin and one extensor below it. Minimising Σ (F_i/F_max,i)² + (τ_r/R)² subject to Σ d_i F_i + τ_r = τ and
F_i ≥ 0 gives, with the extensor at its zero bound (λ > 0, d_extensor < 0),
    F_i = λ d_i F_max,i² for the flexors, τ_r = λ R², λ = τ / (Σ_flexors d_i² F_max,i² + R²).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

MASS, COM, INERTIA_ZZ, GRAVITY = 2.0, 0.3, 0.02, 9.81  # kg, m, kg·m² about the centre of mass, m/s²
# name: (F_max N, ground point P, body point b)
MUSCLES = {"flexor_a": (300.0, (0.0, 0.20, 0.0), (0.10, 0.0, 0.0)),
           "flexor_b": (500.0, (0.03, 0.25, 0.0), (0.15, 0.0, 0.0)),
           "extensor": (400.0, (0.0, -0.15, 0.0), (0.08, 0.0, 0.0))}
COORDINATE = "q"


def motion(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q̇, q̈ (rad): a slow swing about 0.3 rad."""
    w = 2 * np.pi * 0.5
    return 0.3 + 0.4 * np.sin(w * t), 0.4 * w * np.cos(w * t), -0.4 * w**2 * np.sin(w * t)


def torque(q, qdd) -> np.ndarray:
    return (INERTIA_ZZ + MASS * COM**2) * qdd + MASS * GRAVITY * COM * np.cos(q)


def moment_arm(q: np.ndarray, muscle: str) -> np.ndarray:
    _, P, b = MUSCLES[muscle]
    c, s = np.cos(q), np.sin(q)
    B = np.stack([c * b[0] - s * b[1], s * b[0] + c * b[1]], axis=-1)
    D = np.asarray(P[:2]) - B
    return (B[..., 0] * D[..., 1] - B[..., 1] * D[..., 0]) / np.linalg.norm(D, axis=-1)


def closed_form(t: np.ndarray, reserve: float) -> dict[str, np.ndarray]:
    """Each muscle's force (N) and the reserve's torque (N·m) at times t."""
    q, _, qdd = motion(t)
    tau = torque(q, qdd)
    d = {m: moment_arm(q, m) for m in MUSCLES}
    flexors = [m for m in MUSCLES if m.startswith("flexor")]
    lam = tau / (sum(d[m] ** 2 * MUSCLES[m][0] ** 2 for m in flexors) + reserve**2)
    assert np.all(lam > 0) and np.all(d["extensor"] < 0) and np.all(np.stack([d[m] for m in flexors]) > 0)
    out = {m: lam * d[m] * MUSCLES[m][0] ** 2 for m in flexors}
    out["extensor"] = np.zeros_like(t)
    out[f"reserve_{COORDINATE}"] = lam * reserve**2
    return out


def _vec(v) -> str:
    return " ".join(repr(float(x)) for x in v)


def _muscle(name: str) -> str:
    fmax, P, b = MUSCLES[name]
    return f"""
        <Millard2012EquilibriumMuscle name="{name}">
          <GeometryPath name="path"><PathPointSet><objects>
            <PathPoint name="{name}-P"><socket_parent_frame>/ground</socket_parent_frame>
              <location>{_vec(P)}</location></PathPoint>
            <PathPoint name="{name}-B"><socket_parent_frame>/bodyset/arm</socket_parent_frame>
              <location>{_vec(b)}</location></PathPoint>
          </objects><groups /></PathPointSet></GeometryPath>
          <max_isometric_force>{fmax}</max_isometric_force>
          <optimal_fiber_length>0.1</optimal_fiber_length>
          <tendon_slack_length>0.1</tendon_slack_length>
          <pennation_angle_at_optimal>0</pennation_angle_at_optimal>
        </Millard2012EquilibriumMuscle>"""


def write_model(path: str | Path) -> Path:
    """The pendulum as an OpenSim 4.0 .osim file."""
    muscles = "".join(_muscle(m) for m in MUSCLES)
    text = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="pendulum">
    <Ground name="ground" />
    <gravity>0 {-GRAVITY} 0</gravity>
    <BodySet name="bodyset"><objects>
      <Body name="arm">
        <mass>{MASS}</mass>
        <mass_center>{COM} 0 0</mass_center>
        <inertia>{INERTIA_ZZ} {INERTIA_ZZ} {INERTIA_ZZ} 0 0 0</inertia>
      </Body>
    </objects><groups /></BodySet>
    <JointSet name="jointset"><objects>
      <PinJoint name="pin">
        <socket_parent_frame>ground_offset</socket_parent_frame>
        <socket_child_frame>arm_offset</socket_child_frame>
        <coordinates><Coordinate name="{COORDINATE}">
          <default_value>0.3</default_value><range>-3 3</range><clamped>false</clamped>
        </Coordinate></coordinates>
        <frames>
          <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent>
            <translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
          <PhysicalOffsetFrame name="arm_offset"><socket_parent>/bodyset/arm</socket_parent>
            <translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
        </frames>
      </PinJoint>
    </objects><groups /></JointSet>
    <ForceSet name="forceset"><objects>{muscles}
    </objects><groups /></ForceSet>
  </Model>
</OpenSimDocument>
"""
    path = Path(path)
    path.write_text(text)
    return path
