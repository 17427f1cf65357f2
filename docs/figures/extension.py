"""Draw docs/figures/extension.svg: the extension crane's path points and its telescopic stage.

Run from the project root: ``python docs/figures/extension.py``. The crane is the built-in
example with an extension (``hydrotraj example --write DIR --crane extension``), drawn from
its built model at the IK solutions of its task's path points, each pose in the vertical plane
through the slew axis and the load (reach from the slew axis, height): the points lie where
the task file puts them, whatever the slew.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib
import numpy as np
import pinocchio as pin
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from hydrotraj.files import build, examples
from hydrotraj.files.reading import parse_yaml

EXAMPLE = "extension_crane"
FRAMES = ("jib", "extension", "level")
"""The frames drawn at the first point: the jib's, the stage's (it slides along the jib's x)
and the level joint's (at the stage's tip)."""
AXIS = 0.5  # drawn length of the frame axes, m
COLOURS = {"S": "black", "M": "0.45", "E": "0.65"}


def _case():
    machine = parse_yaml(examples.example_text("machine.yaml", EXAMPLE), "machine.yaml")
    task = parse_yaml(examples.example_text("task.yaml", EXAMPLE), "task.yaml")
    return build.case_from_dicts(machine, task)


class _Pose:
    """The model's frames at one path point, seen in that pose's vertical plane."""

    def __init__(self, case, q_ind: np.ndarray) -> None:
        self.plant = case.plant
        self.loaded = case.plant.loaded_model(case.params.load)
        self.q = case.plant.coupling.full(q_ind[None, :])[0]
        self.data = self.loaded.model.createData()
        pin.forwardKinematics(self.loaded.model, self.data, self.q)
        pin.updateFramePlacements(self.loaded.model, self.data)
        slew = self.q[self.plant.chain.index("slew")]
        self.out = np.array([np.cos(slew), np.sin(slew), 0.0])

    def side(self, point: np.ndarray) -> tuple[float, float]:
        """(reach from the slew axis, height) of a base-frame point, m."""
        return float(point @ self.out), float(point[2])

    def frame(self, joint: str) -> pin.SE3:
        return self.data.oMi[self.plant.chain.index(joint) + 1]

    def point(self, link: str, local: list[float]) -> tuple[float, float]:
        frame = self.plant.chain.links[link]
        placement = self.data.oMi[frame.joint + 1] if frame.joint >= 0 else self.data.oMi[0]
        return self.side(placement.act(frame.placement.act(np.asarray(local, dtype=float))))

    def load(self) -> tuple[float, float]:
        return self.side(self.data.oMf[self.loaded.load_frame].translation)


def _draw_pose(ax: Axes, pose: _Pose, name: str, spec) -> None:
    colour = COLOURS[name]
    chain = pose.plant.chain
    joints = [pose.side(pose.data.oMi[0].translation)]
    joints += [pose.side(pose.data.oMi[k + 1].translation) for k in range(chain.nq)]
    jib, stage = chain.index("jib") + 1, chain.index("extension") + 1
    ax.plot(*zip(*joints[: jib + 1], strict=True), color=colour, lw=3, solid_capstyle="round")
    # The jib's tube (3.0 m from its pivot), and the stage's body sliding in it.
    tube = pose.data.oMi[jib]
    ax.plot(*zip(joints[jib], pose.side(tube.act(np.array([3.0, 0.0, 0.0]))), strict=True),
            color=colour, lw=6, solid_capstyle="butt", alpha=0.5)  # fmt: skip
    body = next(row.body for row in spec.dh.joints if row.name == "extension")
    ends = [body.com[0] - body.box[0] / 2, body.com[0] + body.box[0] / 2]
    placement = pose.data.oMi[stage]
    ax.plot(*zip(*(pose.side(placement.act(np.array([x, 0.0, 0.0]))) for x in ends),
                 strict=True), color="tab:orange", lw=3, solid_capstyle="butt")  # fmt: skip
    ax.plot(*zip(*joints[stage + 1 :], pose.load(), strict=True), color=colour, lw=1.5)
    for actuator in spec.actuators:
        if actuator.type != "cylinder":
            continue
        ends = [
            pose.point(end.link, list(end.point)) for end in (actuator.base_end, actuator.rod_end)
        ]
        ax.plot(*zip(*ends, strict=True), color="tab:green", lw=1.5, alpha=0.9)
        ax.plot(*zip(*ends, strict=True), "o", mfc="white", mec="tab:green", ms=4)
    ax.plot(*pose.load(), "s", color=colour, ms=8)
    ax.annotate(f"{name}: extension {pose.q[stage - 1]:.1f} m", pose.load(), (8, -4),
                textcoords="offset points", fontsize=8, color=colour)  # fmt: skip


def _draw_frames(ax: Axes, pose: _Pose) -> None:
    for joint in FRAMES:
        placement = pose.frame(joint)
        ox, oz = pose.side(placement.translation)
        for column, colour in ((0, "tab:red"), (2, "tab:blue")):
            tip = pose.side(placement.translation + placement.rotation[:, column] * AXIS)
            if np.hypot(tip[0] - ox, tip[1] - oz) < 0.2 * AXIS:
                ax.plot(ox, oz, marker="o", ms=9, mfc="none", mec=colour, mew=1.2)
                continue
            ax.annotate("", tip, (ox, oz), arrowprops={"arrowstyle": "->", "color": colour})
        ax.annotate(joint, (ox, oz), (-6, 10), textcoords="offset points", fontsize=8)
    jib, stage = pose.frame("jib"), pose.frame("extension")
    start, end = pose.side(jib.translation), pose.side(stage.translation)
    ax.annotate("", end, start, arrowprops={"arrowstyle": "<->", "color": "tab:orange"})
    middle = ((start[0] + end[0]) / 2, (start[1] + end[1]) / 2)
    q = float(np.linalg.norm(stage.translation - jib.translation))
    ax.annotate(f"q = {q:.1f} m along the jib's x", middle, (-75, -30),
                textcoords="offset points", fontsize=8, color="tab:orange")  # fmt: skip


def draw(path: Path) -> None:
    case = _case()
    spec = build.machine_from_dict(
        parse_yaml(examples.example_text("machine.yaml", EXAMPLE), "machine.yaml"),
        "machine.yaml",
    )
    waypoints = case.path().waypoints
    fig = Figure(figsize=(8.0, 5.5))
    ax = fig.subplots()
    poses = [_Pose(case, q) for q in waypoints]
    for pose, target in zip(poses, case.task.targets, strict=True):
        _draw_pose(ax, pose, target.name, spec)
    _draw_frames(ax, poses[0])
    ax.plot([], [], color="0.6", lw=6, label="the jib's tube")
    ax.plot([], [], color="tab:orange", lw=3, label="the stage sliding in it (its body)")
    ax.plot([], [], color="tab:green", lw=2, marker="o", mfc="white", label="cylinders, pins")
    ax.plot([], [], "s", color="black", label="load's centre of mass: the path point")
    ax.set_aspect("equal")
    ax.set_xlabel("reach from the slew axis (m)")
    ax.set_ylabel("height above the base (m)")
    ax.set_title("Extension crane at S, M, E, each in its slew plane: frame x red, z blue")
    ax.legend(loc="lower left", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    # Fixed ids and no date: the same model draws the same file.
    with matplotlib.rc_context({"svg.hashsalt": "hydrotraj"}):
        fig.savefig(path, metadata={"Date": None})


if __name__ == "__main__":
    draw(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("extension.svg"))
