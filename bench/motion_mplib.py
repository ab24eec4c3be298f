"""MPlib beside our planner and plain OMPL, on the same UR5 queries in the same run.

`python -m bench motion_mplib [--queries=N]`: bench/motion's tabletop scenes and pick/place
queries (same seed, same draws), planned by `robot.motion.MotionPlanner`, by plain OMPL RRTConnect
(bench/motion's `_raw_ompl`) and by MPlib (haosulab/MPlib: RRTConnect, its simplifier and TOPP-RA,
FCL collision checking). MPlib pins numpy < 2, so it runs in a virtual environment of its own that
this bench makes once (`~/.cache/mimic/bench-mplib`, `pip install mplib==0.2.1`) and is fed a JSON
job: our URDF (mesh paths made relative, as MPlib wants), the obstacles as boxes and cylinders,
an SRDF that disables exactly the link pairs `robot.collision` does not check, and the queries.
Every MPlib path is then checked by our pybullet checker (margin 0), so that a fast answer that
goes through a bottle would show. Without a network or pip, the MPlib rows say why they are missing.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench.motion import SEED, _queries, _raw_ompl, _scene, _stats

MPLIB = "mplib==0.2.1"
VENV = Path(os.environ.get("MIMIC_BENCH_MPLIB_VENV", Path.home() / ".cache" / "mimic" / "bench-mplib"))

WORKER = r"""
import json, sys, time
import numpy as np
import mplib
from mplib.collision_detection import fcl

job = json.load(open(sys.argv[1]))
out = []
for k, scene in enumerate(job["scenes"]):
    objects = []
    for i, ob in enumerate(scene["obstacles"]):
        geom = fcl.Box(*ob["size"]) if ob["kind"] == "box" else fcl.Cylinder(ob["radius"], ob["height"])
        pose = mplib.Pose(p=np.array(ob["xyz"]), q=np.array(ob["wxyz"]))
        shape = fcl.CollisionObject(geom, mplib.Pose())
        objects.append(fcl.FCLObject(f"ob{i}", pose, [shape], [mplib.Pose()]))
    planner = mplib.Planner(job["urdf"], "tool0", srdf=job["srdf"], objects=objects,
                            joint_vel_limits=[np.pi] * 6, joint_acc_limits=[3.0] * 6)
    acm = planner.planning_world.get_allowed_collision_matrix()
    acm.set_entry("base_link", "ob0", True)  # the fixed base stands on the table, as in robot.collision
    for qs, qg in scene["queries"]:
        current = planner.pad_move_group_qpos(np.array(qs))
        for j, name in enumerate(planner.user_joint_names):
            if name.startswith("rg2_finger"):
                current[j] = job["finger"]  # open, as in the pybullet scenes
        t0 = time.perf_counter()
        r = planner.plan_qpos([np.array(qg)], current, time_step=1 / 240, planning_time=2.0, rrt_range=0.1)
        ms = (time.perf_counter() - t0) * 1000.0
        ok = r["status"] == "Success"
        path = np.asarray(r["position"])[::4].tolist() if ok else []
        out.append({"scene": k, "ms": ms, "ok": ok, "status": str(r["status"]), "path": path})
json.dump(out, open(sys.argv[2], "w"))
"""


def _venv_python() -> tuple[Path | None, str]:
    """The MPlib venv's python, made (once) when missing; (None, why) when it cannot be."""
    python = VENV / "bin" / "python"
    if python.exists():
        return python, ""
    try:
        subprocess.run(
            [sys.executable, "-m", "venv", str(VENV)], check=True, capture_output=True, timeout=300
        )
        subprocess.run(
            [str(python), "-m", "pip", "install", "-q", MPLIB], check=True, capture_output=True, timeout=900
        )
    except (subprocess.SubprocessError, OSError) as exc:
        err = getattr(exc, "stderr", b"") or b""
        return None, f"could not make the MPlib venv at {VENV}: {err.decode(errors='replace')[-300:] or exc}"
    return python, ""


def _urdf_for_mplib(folder: Path) -> Path:
    """Our UR5 + RG2 URDF with mesh paths relative to its folder (MPlib prefixes absolute ones)."""
    from robot.arm import build_urdf

    text = build_urdf().read_text()
    text = re.sub(r'filename="(/[^"]+)"', lambda m: f'filename="{os.path.relpath(m.group(1), folder)}"', text)
    out = folder / "ur5_rg2.urdf"
    out.write_text(text)
    return out


def _srdf(arm, checker) -> str:  # noqa: ANN001
    """Disable every link pair robot.collision does not check against each other."""
    names = dict(arm.link_names)
    checked = {frozenset((names[a], names[b])) for a, b in checker.topology.self_pairs}
    links = sorted(set(names.values()) | {"world"})
    lines = ['<?xml version="1.0"?>', '<robot name="ur5_rg2">']
    for i, a in enumerate(links):
        for b in links[i + 1 :]:
            if frozenset((a, b)) not in checked:
                lines.append(f'  <disable_collisions link1="{a}" link2="{b}" reason="Never"/>')
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def _obstacles(cid: int, bodies: list[int]) -> list[dict[str, object]]:
    import pybullet as p

    out: list[dict[str, object]] = []
    for body in bodies:
        shape = p.getCollisionShapeData(body, -1, physicsClientId=cid)[0]
        pos, orn = p.getBasePositionAndOrientation(body, physicsClientId=cid)
        ob: dict[str, object] = {"xyz": list(pos), "wxyz": [orn[3], orn[0], orn[1], orn[2]]}
        if shape[2] == p.GEOM_BOX:
            ob.update(kind="box", size=list(shape[3]))
        elif shape[2] == p.GEOM_CYLINDER:
            ob.update(kind="cylinder", height=shape[3][0], radius=shape[3][1])
        else:
            raise ValueError(f"body {body}: no MPlib shape for pybullet geometry {shape[2]}")
        out.append(ob)
    return out


def main(argv: list[str] | None = None) -> int:
    import pybullet as p

    from robot.collision import CollisionChecker
    from robot.motion import MotionPlanner
    from robot.quiet import quiet_ompl

    quiet_ompl()
    n_queries = next((int(a.split("=", 1)[1]) for a in (argv or []) if a.startswith("--queries=")), 80)
    python, why = _venv_python()
    rng = np.random.default_rng(SEED)
    work = Path(tempfile.mkdtemp(prefix="mimic-mplib-"))
    from robot.arm import GRIPPER_STROKE

    job: dict[str, object] = {"urdf": str(_urdf_for_mplib(work)), "scenes": [], "finger": GRIPPER_STROKE / 2}
    ours: list[float] = []
    raw: list[float] = []
    fails = {"ours": 0, "raw": 0}
    checkers = []
    scenes = 4
    for k in range(scenes):  # the very draws of bench/motion's planning table
        scene = _scene(rng)
        obstacles = [scene.table] + [o[0] for o in scene.objects]
        checker = CollisionChecker(scene.arm, obstacles, margin=0.0)  # type: ignore[arg-type]
        planner = MotionPlanner(scene.arm, checker, time_limit=2.0, seed=SEED + k)  # type: ignore[arg-type]
        queries = _queries(scene, rng, n_queries // scenes)
        with checker.preserved():
            hard = [
                qq for qq in _queries(scene, rng, 6 * n_queries // scenes) if not planner._segment_free(*qq)
            ]
        chosen = queries + hard[: n_queries // scenes // 2]
        for i, (qs, qg) in enumerate(chosen):
            result = planner.plan(qs, qg)
            ms_raw, ok_raw = _raw_ompl(checker, qs, qg, 2.0, SEED + 100 * k + i + 1)
            ours.append(result.planning_ms)
            raw.append(ms_raw)
            fails["ours"] += not result.ok
            fails["raw"] += not ok_raw
        job["srdf"] = str(work / "ur5_rg2.srdf")
        (work / "ur5_rg2.srdf").write_text(_srdf(scene.arm, checker))
        job["scenes"].append(  # type: ignore[attr-defined]
            {
                "obstacles": _obstacles(scene.cid, obstacles),
                "queries": [[a.tolist(), b.tolist()] for a, b in chosen],
            }
        )
        checkers.append((scene, checker))
    print(
        f"\nPlanning per query ({len(ours)} tabletop pick/place queries, {scenes} scenes, seed {SEED};"
        " limit 2 s)"
    )
    print(f"{'':44} {'median':>8} {'p95':>8}   ms  failures")
    print(f"{'MotionPlanner.plan (incl. TOPP-RA)':44} {_stats(ours)}  {fails['ours']:8d}")
    print(f"{'plain OMPL RRTConnect (no simplification)':44} {_stats(raw)}  {fails['raw']:8d}")
    if python is None:
        print(f"{'MPlib':44} skipped: {why}")
    else:
        (work / "job.json").write_text(json.dumps(job))
        t0 = time.perf_counter()
        run = subprocess.run(
            [str(python), "-c", WORKER, str(work / "job.json"), str(work / "out.json")],
            capture_output=True,
            text=True,
            timeout=1800,
        )
        if run.returncode != 0:
            print(f"{'MPlib':44} failed: {run.stderr.strip()[-300:]}")
        else:
            res = json.loads((work / "out.json").read_text())
            bad_paths, example = 0, ""
            for r in res:
                if not r["ok"]:
                    continue
                scene, checker = checkers[r["scene"]]
                with checker.preserved():
                    contacts = [c for c in (checker.first_contact(q[:6]) for q in r["path"]) if c]
                bad_paths += bool(contacts)
                example = example or (contacts[0] if contacts else "")
            ms = [r["ms"] for r in res]
            failed = sum(not r["ok"] for r in res)
            print(f"{'MPlib plan_qpos (RRTConnect, simplify, TOPP)':44} {_stats(ms)}  {failed:8d}")
            print(
                f"  MPlib paths that pybullet finds in collision: {bad_paths} of {sum(r['ok'] for r in res)}"
                f" (worker {time.perf_counter() - t0:.1f} s)"
            )
            if example:
                print(f"  e.g. {example}")
    for scene, _ in checkers:
        p.disconnect(scene.cid)
    return 0
