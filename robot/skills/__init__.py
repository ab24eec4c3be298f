"""One skill per primitive, built from planned motions and played through an executor.

A skill reads the objects' poses `{class, x, y, theta}` from a pose source (what the camera would
report), plans each motion with `robot.motion.MotionPlanner` against the cell model as it is now,
plays it through the executor (the simulated arm, `robot.skills.sim`, or the real UR5), and goes on
to the next motion; a motion that fails stops the skill with a `SkillResult` whose status and
cause say why (unreachable, no path within the time limit, a grasp that closed on nothing, an
object lost on the way).

Modules: `executor` (the protocols), `sim` (pybullet as executor and pose source), `motions`
(shared motion helpers), `grasps` (grasp poses), one module per primitive (`idle`, `move`,
`pick`, `place`, `push`, `tilt`, `rotate`; each docstring says what it does), `runner` (`Skills`).
"""

from robot.skills.executor import Executor, Played, PlayStatus, PoseSource
from robot.skills.grasps import Held, side_grasp_tcp
from robot.skills.result import SkillFailed, SkillResult, SkillStatus
from robot.skills.runner import PRIMITIVES, Skills
from robot.skills.sim import SimExecutor, WorldPoses

__all__ = [
    "PRIMITIVES",
    "Executor",
    "Held",
    "PlayStatus",
    "Played",
    "PoseSource",
    "SimExecutor",
    "SkillFailed",
    "SkillResult",
    "SkillStatus",
    "Skills",
    "WorldPoses",
    "side_grasp_tcp",
]
