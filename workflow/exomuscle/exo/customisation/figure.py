"""A 3-D stick figure of the device on the arm at a few frames of each task (matplotlib): the user's chain
(thorax origin, clavicle, scapula, GH, elbow, wrist, hand) and every device link through its anchor points, with
the loop closed by Newton's method. Thorax frame: x anterior, y up, z lateral (right arm)."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from exomuscle.exo.device.definition import Device  # noqa: E402
from exomuscle.exo.device.loop import Loop  # noqa: E402
from exomuscle.exo.device.symbolic import SymbolicDevice  # noqa: E402
from exomuscle.model.definition import Model  # noqa: E402
from exomuscle.model.numeric import body_poses  # noqa: E402
from exomuscle.model.symbolic import SymbolicModel  # noqa: E402

USER_CHAIN = ("thorax", "clavicle", "scapula", "humerus", "ulna", "radius", "hand")


def _user_points(model: Model, q: np.ndarray) -> np.ndarray:
    poses = body_poses(model, q)
    pts = [poses[b][1] for b in USER_CHAIN if b in poses]
    R_r, p_r = poses["radius"]
    pts.insert(-1, p_r + R_r @ np.asarray(model.joint("radiocarpal").location))  # the wrist centre
    return np.array(pts)


def _device_segments(device: Device, frames: np.ndarray, reference: np.ndarray) -> list[np.ndarray]:
    """Each link's anchor segments (and its joint's line from the parent origin), posed by `frames`."""
    links = list(device.links)
    pose = {link: (frames[:9, i].reshape(3, 3), frames[9:, i]) for i, link in enumerate(links)}
    ref = {link: reference[9:, i] for i, link in enumerate(links)}
    out = []
    for j in device.joints:
        out.append(np.array([pose[j.parent][1], pose[j.child][1]]))
    for link, named in device.info.get("anchors", {}).items():
        R, p = pose[link]
        for value in named.values():
            arr = np.atleast_2d(np.asarray(value, float))
            out.append(np.array([p + R @ (x - ref[link]) for x in arr]))
    return out


def device_on_arm(model: Model, device: Device, tasks: dict[str, np.ndarray], frames_per_task: int, path) -> None:
    """One row per task, `frames_per_task` evenly spread frames; tasks: name -> q_u (N, n_u)."""
    sdev = SymbolicDevice(device, SymbolicModel(model))
    loop, link_frames = Loop(sdev), sdev.link_frames()
    reference = np.asarray(link_frames(np.zeros(device.n_q)))
    fig = plt.figure(figsize=(3.2 * frames_per_task, 3.2 * len(tasks)))
    for r, (task, q) in enumerate(tasks.items()):
        q_v = loop.solve_path(q)
        picks = np.unique(np.linspace(0, len(q) - 1, frames_per_task).round().astype(int))
        for c, k in enumerate(picks):
            ax = fig.add_subplot(len(tasks), frames_per_task, r * frames_per_task + c + 1, projection="3d")
            user = _user_points(model, q[k])
            ax.plot(user[:, 0], user[:, 2], user[:, 1], "-o", color="0.35", ms=2.5, lw=2, label="arm")
            for seg in _device_segments(device, np.asarray(link_frames(q_v[k])), reference):
                ax.plot(seg[:, 0], seg[:, 2], seg[:, 1], "-", color="tab:orange", lw=1.2)
            ax.set_title(f"{task.upper()} frame {k}", fontsize=8)
            ax.set_xlim(-0.25, 0.35), ax.set_ylim(-0.05, 0.55), ax.set_zlim(-0.6, 0.15)
            ax.set_xlabel("x ant (m)", fontsize=6), ax.set_ylabel("z lat (m)", fontsize=6)
            ax.set_zlabel("y up (m)", fontsize=6)
            ax.tick_params(labelsize=5)
            ax.view_init(elev=20, azim=-60)
    fig.suptitle("Customised device (orange) on the arm (grey), loop closed by Newton; thorax frame", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
