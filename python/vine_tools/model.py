"""The robot model's shape for a measured configuration, from libvine itself: a long-running
`vine kinematics fk --input - --output -` answers (alpha, p1, p2, p3) with (phi, theta, l)
(the equilibrium solve of Sec. III, docs/kinematics.md), so Python never re-implements it.

From (phi, theta, l) the constant-curvature arc is geometry (DESIGN.md section 2): the point at
arc length s is (l/theta) [(1 - cos(theta s/l)) cos phi, (1 - cos(theta s/l)) sin phi,
sin(theta s/l)], and R_BaseTip is the rotation by theta about (-sin phi, cos phi, 0).
"""
import dataclasses
import math
import subprocess

import numpy as np


@dataclasses.dataclass
class Shape:
    phi_rad: float
    theta_rad: float
    length_m: float
    tip_m: tuple            # p_BaseTip_Base [m], from libvine
    R_BaseTip: np.ndarray   # 3x3
    backbone_m: list        # points along the arc, base to tip [m]


def arc_point(phi, theta, length, s):
    """The backbone point at arc length s of the arc (phi, theta, l); series near straight."""
    a = theta * s / length if length > 0 else 0.0
    if abs(a) < 1e-6:
        lateral, axial = s * a / 2.0, s * (1.0 - a * a / 6.0)   # (1 - cos a)/a, sin a / a
    else:
        lateral, axial = s * (1.0 - math.cos(a)) / a, s * math.sin(a) / a
    return (lateral * math.cos(phi), lateral * math.sin(phi), axial)


def rotation_base_tip(phi, theta):
    """R_BaseTip: rotation by theta about the unit axis (-sin phi, cos phi, 0) (Rodrigues)."""
    k = np.array([-math.sin(phi), math.cos(phi), 0.0])
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(theta) * K + (1.0 - math.cos(theta)) * (K @ K)


class ModelShapes:
    """Callable (alpha, pressures_kpa) -> Shape through one `vine kinematics fk` stream.
    Pressures beyond the robot's limits are extrapolated (--extrapolate), never negative."""

    def __init__(self, vine, robot_yaml, points=20):
        self._points = points
        self._process = subprocess.Popen([vine, "kinematics", "fk", "--robot", robot_yaml, "--extrapolate",
                                          "--input", "-", "--output", "-"],
                                         stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
        self._process.stdin.write("alpha,p1_kpa,p2_kpa,p3_kpa\n")
        self._process.stdin.flush()
        header = self._process.stdout.readline().strip().split(",")
        if header[:4] != ["alpha", "p1_kpa", "p2_kpa", "p3_kpa"]:
            self.close()
            raise RuntimeError(f"vine kinematics fk --input -: unexpected header {header} (robot {robot_yaml})")
        self._columns = header

    def __call__(self, alpha, pressures_kpa):
        if not (alpha > 0 and all(math.isfinite(p) and p >= 0 for p in pressures_kpa)):
            return None
        self._process.stdin.write(",".join(repr(float(v)) for v in [alpha, *pressures_kpa]) + "\n")
        self._process.stdin.flush()
        line = self._process.stdout.readline()
        if not line:
            raise RuntimeError("vine kinematics fk --input - ended early (exit %s)" % self._process.poll())
        row = dict(zip(self._columns, map(float, line.split(","))))
        phi, theta, length = row["phi_rad"], row["theta_rad"], row["length_m"]
        backbone = [arc_point(phi, theta, length, length * k / (self._points - 1)) for k in range(self._points)]
        return Shape(phi, theta, length, (row["x_m"], row["y_m"], row["z_m"]), rotation_base_tip(phi, theta), backbone)

    def close(self):
        if self._process.poll() is None:
            self._process.stdin.close()
            self._process.wait(timeout=10)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
