"""Objects from plain specs: the catalog's size, shape, colour and mass become pybullet bodies.

The robot never reads the catalog; `mimic/` builds an `ObjectSpec` per class and hands it here.
Every object's frame sits at the centre of its footprint on the table (z = 0 is its bottom), its x
axis along the long side (the PCA axis theta of perception). Collision shapes are primitives or
small convex hulls, so contacts stay cheap at 240 Hz.

Bottles are multi-link bodies (pybullet keeps at most 16 collision shapes per link): the base is
the hollow shell (a bottom disc and a ring of wall boxes), a second link on a fixed joint the
conical shoulder (a funnel, 55 deg) and the neck ring. A capped bottle has two more links: the
thread, a massless slider on a prismatic joint along the axis, and the cap on a revolute joint on
it. The thread is a friction torque on the cap's joint (a velocity motor at rest, CAP_THREAD_TORQUE)
and a helix: pybullet has no screw joint, so `Thread.update`, called every physics step by the
world, drives the slider to pitch * angle / 2 pi with a stiff servo (the cap rises as it turns).
Past CAP_FREE_TURNS the thread lets go: the cap link vanishes (no collision, invisible) and a free
cap body takes its place, pose and velocity, held by nothing but what touches it. `cap_angle`
reads how far it turned.

A bottle may hold content: small spheres (CONTENT_RADIUS) that run out of the mouth once the bottle
is tilted past about 125 deg. They are made cheap: they never collide with each other (a collision
filter), they may sleep, and nothing else about them is faked. A bottle that will be unscrewed
can stand in a holder, a fixture on the table: a low ring with two slots that two fins on the
bottle's foot sit in, so the cap's torque cannot spin the bottle, while lifting it out is free.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pybullet as p
import pybullet_data

SHAPES = ("box", "open-box", "cylinder", "sphere", "capsule", "ellipsoid", "bottle", "plate", "bowl", "zone")

# Friction: rubbery enough for a pad grasp, a little rolling resistance so round things settle.
OBJECT_FRICTION = 1.0
ROLLING_FRICTION = 0.0005
SPINNING_FRICTION = 0.002
# The thread of a loosened 28-38 mm screw cap: running torque 0.15 N*m (a sealed cap breaks loose at
# 1-2 N*m; ours is past that), 3 mm pitch, free after 1.1 turns (PCO-1881 closures take about 1).
# An RG2 at 40 N with pads of friction 1.0 on a 35 mm cap can apply 2 * 40 * 1.0 * 0.0175 = 1.4 N*m.
CAP_THREAD_TORQUE = 0.15  # N*m
CAP_FRICTION_TORQUE = CAP_THREAD_TORQUE  # the name the demonstrating person reads
CAP_PITCH = 0.003  # m per turn
CAP_FREE_TURNS = 1.1
CAP_INERTIA = 1e-3  # kg*m^2, see Thread.engage
THREAD_SERVO_FORCE = 200.0  # N: stiff enough that the slider keeps to the helix
CONTENT_RADIUS = 0.0055  # m: 24 of them fill the bottle's lower third
CONTENT_MASS = 0.003  # kg
CONTENT_GROUP = 4  # collision group of content spheres: they collide with everything but each other
HOLDER_HEIGHT = 0.025  # m
FIN_LENGTH = 0.009  # m, radially out of the bottle's foot
FIN_WIDTH = 0.006  # m
# The holder's play: between the ring and the shell's outermost corners (its 12 wall boxes reach
# 3.5% past the radius) about 2 mm, and as much on each side of a fin in its slot (about 4 degrees).
HOLDER_GAP = 0.003  # m, from the bottle's radius to the ring
SLOT_CLEARANCE = 0.0025  # m, each side of a fin
BOTTLE_WALL = 0.004  # m
SHOULDER_SLOPE = math.radians(55.0)  # steep enough that content runs out past 125 deg of tilt
_SPHERE_MESH = str(Path(pybullet_data.getDataPath()) / "sphere_smooth.obj")


@dataclass(frozen=True)
class ObjectSpec:
    """What the simulation needs of a catalog class; `extra` holds cap_diameter, cap_height, wall."""

    name: str
    shape: str
    size: tuple[float, float, float]
    colour: tuple[float, float, float]
    mass: float
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ValueError(f"{self.name}: unknown shape {self.shape!r}; use one of {', '.join(SHAPES)}")
        if len(self.size) != 3 or any(float(s) < 0 for s in self.size):
            raise ValueError(f"{self.name}: size must be three non-negative lengths, got {self.size}")

    @property
    def height(self) -> float:
        return float(self.size[2])

    @property
    def footprint_radius(self) -> float:
        """Radius of a circle around the footprint (for collision-free placement)."""
        return 0.5 * math.hypot(self.size[0], self.size[1])


@dataclass
class SimObject:
    """A spawned object: its body, its cap's thread (capped bottles), its content spheres, and what
    else belongs to it in the cell (a bottle's holder)."""

    spec: ObjectSpec
    body: int
    cap_joint: int | None = None
    content: list[int] = field(default_factory=list)
    thread: Thread | None = None
    holder: int | None = None
    surface_z: float | None = None  # height of what it offers to lie on, where not its top (a palm)

    @property
    def cap_body(self) -> int | None:
        """The cap as a free body once the thread let go of it, else None."""
        return self.thread.free_cap if self.thread is not None else None

    @property
    def name(self) -> str:
        return self.spec.name


def spawn_object(
    client: int,
    spec: ObjectSpec,
    x: float,
    y: float,
    theta: float,
    *,
    open_bottle: bool = False,
    content: int = 0,
    z: float = 0.0,
    holder: bool = False,
) -> SimObject:
    """Create `spec` resting on the surface at height `z`, centred at (x, y), long axis at `theta`;
    a bottle with `holder` stands keyed in a fixture (see the module's docstring)."""
    quat = p.getQuaternionFromEuler((0.0, 0.0, theta))
    rgba = [*map(float, spec.colour), 1.0]
    if spec.shape == "bottle":
        return _spawn_bottle(client, spec, (x, y, z), quat, rgba, open_bottle, content, holder)
    shapes = _parts(spec)
    if spec.shape == "zone":  # a marked area: seen by the camera, never collided with
        vis = p.createVisualShape(
            p.GEOM_BOX,
            halfExtents=[spec.size[0] / 2, spec.size[1] / 2, 0.0005],
            rgbaColor=rgba,
            physicsClientId=client,
        )
        body = p.createMultiBody(
            0.0, -1, vis, basePosition=(x, y, z + 0.0005), baseOrientation=quat, physicsClientId=client
        )
        return SimObject(spec, body)
    col = collision_array(client, shapes)
    vis = visual_array(client, shapes, rgba)
    body = p.createMultiBody(
        float(spec.mass), col, vis, basePosition=(x, y, z), baseOrientation=quat, physicsClientId=client
    )
    _grippy(client, body, -1)
    return SimObject(spec, body)


# --- parts: (geometry, kwargs, offset xyz, orientation quat) in the object frame (bottom centre) ---

Part = tuple[int, dict[str, Any], tuple[float, float, float], tuple[float, float, float, float]]
_UP = (0.0, 0.0, 0.0, 1.0)


def _box(cx: float, cy: float, cz: float, sx: float, sy: float, sz: float, yaw: float = 0.0) -> Part:
    quat = tuple(p.getQuaternionFromEuler((0.0, 0.0, yaw)))
    return (p.GEOM_BOX, {"halfExtents": [sx / 2, sy / 2, sz / 2]}, (cx, cy, cz), quat)  # type: ignore[return-value]


def _ring(radius_in: float, radius_out: float, z0: float, z1: float, n: int) -> list[Part]:
    """A hollow cylinder wall of n boxes (inner radius, outer radius, from z0 to z1)."""
    mid = 0.5 * (radius_in + radius_out)
    # Neighbours' outer corners meet: the arc's length (as it was) left a notch between them,
    # 0.05 mm deep on a bottle's 12 wall boxes and 0.76 mm wide on its neck's 8.
    width = 2.0 * radius_out * math.tan(math.pi / n) * 1.001
    parts = []
    for k in range(n):
        a = 2.0 * math.pi * k / n
        parts.append(
            _box(
                mid * math.cos(a),
                mid * math.sin(a),
                0.5 * (z0 + z1),
                radius_out - radius_in,
                width,
                z1 - z0,
                a,
            )
        )
    return parts


def _cone(r_in: float, r_out: float, z_out: float, rise: float, thick: float, n: int) -> list[Part]:
    """A sloped annulus of n plates: at r_out it sits at z_out, at r_in it is `rise` higher."""
    length = math.hypot(r_out - r_in, rise)
    slope = math.atan2(rise, r_out - r_in)
    mid = 0.5 * (r_in + r_out)
    width = 2.0 * math.pi * r_out / n * 1.05
    parts = []
    for k in range(n):
        a = 2.0 * math.pi * k / n
        quat = tuple(p.getQuaternionFromEuler((0.0, slope, a)))
        parts.append(
            (
                p.GEOM_BOX,
                {"halfExtents": [length / 2, width / 2, thick / 2]},
                (mid * math.cos(a), mid * math.sin(a), z_out + rise / 2),
                quat,
            )
        )
    return parts  # type: ignore[return-value]


def _ellipsoid_vertices(a: float, b: float, c: float, n: int = 10) -> list[list[float]]:
    verts = []
    for i in range(n + 1):
        phi = math.pi * i / n
        for j in range(2 * n):
            lam = math.pi * j / n
            verts.append(
                [a * math.sin(phi) * math.cos(lam), b * math.sin(phi) * math.sin(lam), c * math.cos(phi)]
            )
    return verts


def _parts(spec: ObjectSpec) -> list[Part]:
    sx, sy, sz = (float(v) for v in spec.size)
    shape = spec.shape
    if shape == "box" or shape == "zone":
        return [_box(0, 0, sz / 2, sx, sy, max(sz, 0.001))]
    if shape in ("cylinder", "plate"):
        r = 0.5 * min(sx, sy)
        return [(p.GEOM_CYLINDER, {"radius": r, "height": sz}, (0, 0, sz / 2), _UP)]
    if shape == "sphere":
        return [(p.GEOM_SPHERE, {"radius": sx / 2}, (0, 0, sx / 2), _UP)]
    if shape == "capsule":
        r = 0.5 * min(sy, sz)
        along_x = tuple(p.getQuaternionFromEuler((0.0, math.pi / 2, 0.0)))
        return [(p.GEOM_CAPSULE, {"radius": r, "height": max(sx - 2 * r, 0.001)}, (0, 0, r), along_x)]  # type: ignore[list-item]
    if shape == "ellipsoid":
        verts = _ellipsoid_vertices(sx / 2, sy / 2, sz / 2)
        return [(p.GEOM_MESH, {"vertices": verts}, (0, 0, sz / 2), _UP)]
    if shape == "open-box":
        w = float(spec.extra.get("wall", 0.006))
        # The walls reach down to the table beside the floor plate: 21 contact points there where
        # the plate alone would give 4, but every other way tried misbehaved. Standing on the plate,
        # a wall's lower face lay open in the box's corner and the physics blew up (complex-1
        # through the camera, seeds 25, 31, 40); from halfway up the plate, the person's hand threw
        # the croissant out of the paper box (the complex-1 demonstration at seed 9).
        return [
            _box(0, 0, w / 2, sx, sy, w),
            _box((sx - w) / 2, 0, sz / 2, w, sy, sz),
            _box(-(sx - w) / 2, 0, sz / 2, w, sy, sz),
            _box(0, (sy - w) / 2, sz / 2, sx - 2 * w, w, sz),
            _box(0, -(sy - w) / 2, sz / 2, sx - 2 * w, w, sz),
        ]
    if shape == "bowl":
        w = float(spec.extra.get("wall", 0.006))
        r = 0.5 * min(sx, sy)
        bottom: Part = (p.GEOM_CYLINDER, {"radius": r, "height": w}, (0, 0, w / 2), _UP)
        return [bottom, *_ring(r - w, r, w, sz, 14)]
    raise ValueError(f"{spec.name}: no parts for shape {shape!r}")


def _shift(part: Part, dz: float) -> Part:
    geom, kw, (x, y, z), orn = part
    return (geom, kw, (x, y, z + dz), orn)


MAX_SHAPES = 16  # pybullet drops shapes beyond 16 per link without a word


def collision_array(client: int, parts: list[Part]) -> int:
    if len(parts) > MAX_SHAPES:
        raise ValueError(f"{len(parts)} collision shapes on one link; pybullet keeps only {MAX_SHAPES}")
    if len(parts) == 1 and parts[0][0] != p.GEOM_MESH:
        geom, kw, pos, orn = parts[0]
        return p.createCollisionShape(
            geom,
            collisionFramePosition=pos,
            collisionFrameOrientation=orn,
            physicsClientId=client,
            **_col_kw(geom, kw),
        )
    if len(parts) == 1:  # convex hull from vertices
        geom, kw, pos, orn = parts[0]
        return p.createCollisionShape(
            geom, vertices=kw["vertices"], collisionFramePosition=pos, physicsClientId=client
        )
    return p.createCollisionShapeArray(
        shapeTypes=[g for g, *_ in parts],
        halfExtents=[kw.get("halfExtents", [0, 0, 0]) for _, kw, *_ in parts],
        radii=[kw.get("radius", 0.0) for _, kw, *_ in parts],
        lengths=[kw.get("height", 0.0) for _, kw, *_ in parts],
        collisionFramePositions=[pos for *_, pos, _ in parts],
        collisionFrameOrientations=[orn for *_, orn in parts],
        physicsClientId=client,
    )


def _col_kw(geom: int, kw: dict[str, Any]) -> dict[str, Any]:
    if geom == p.GEOM_BOX:
        return {"halfExtents": kw["halfExtents"]}
    if geom == p.GEOM_SPHERE:
        return {"radius": kw["radius"]}
    return {"radius": kw["radius"], "height": kw["height"]}


def visual_array(client: int, parts: list[Part], rgba: list[float] | list[list[float]]) -> int:
    """The parts' visual shape; `rgba` one colour for all, or one per part."""
    colours = rgba if isinstance(rgba[0], list) else [rgba] * len(parts)
    rgba = colours[0]
    if len(parts) == 1:
        geom, kw, pos, orn = parts[0]
        if geom == p.GEOM_MESH:
            # Visual ellipsoid: pybullet_data's unit sphere mesh scaled per axis.
            ext = np.array(kw["vertices"]).max(axis=0)
            return p.createVisualShape(
                p.GEOM_MESH,
                fileName=_SPHERE_MESH,
                meshScale=list(ext),
                rgbaColor=rgba,
                visualFramePosition=pos,
                physicsClientId=client,
            )
        extra = {"length": kw["height"]} if geom in (p.GEOM_CYLINDER, p.GEOM_CAPSULE) else {}
        base = {k: v for k, v in kw.items() if k != "height"}
        return p.createVisualShape(
            geom,
            rgbaColor=rgba,
            visualFramePosition=pos,
            visualFrameOrientation=orn,
            physicsClientId=client,
            **base,
            **extra,
        )
    return p.createVisualShapeArray(
        shapeTypes=[g for g, *_ in parts],
        halfExtents=[kw.get("halfExtents", [0, 0, 0]) for _, kw, *_ in parts],
        radii=[kw.get("radius", 0.0) for _, kw, *_ in parts],
        lengths=[kw.get("height", 0.0) for _, kw, *_ in parts],
        visualFramePositions=[pos for *_, pos, _ in parts],
        visualFrameOrientations=[orn for *_, orn in parts],
        rgbaColors=colours,
        physicsClientId=client,
    )


def _grippy(client: int, body: int, link: int, rolls: bool = True) -> None:
    """Pad-grade friction, and (`rolls`) a little rolling and spinning resistance: each costs the
    solver three rows per contact point. Taken off boxes, complex-1 fell to 47/50 (the filled box
    twice not on the person's palm at the end); a bottle's shell, which stands, does without."""
    p.changeDynamics(
        body,
        link,
        lateralFriction=OBJECT_FRICTION,
        rollingFriction=ROLLING_FRICTION if rolls else 0.0,
        spinningFriction=SPINNING_FRICTION if rolls else 0.0,
        physicsClientId=client,
    )


# --- bottles ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class BottleGeometry:
    radius: float  # outer body radius
    neck_radius: float  # outer neck radius (= cap radius)
    shoulder_z: float  # top of the body
    neck_top: float  # top of the neck = bottom of the cap
    cap_height: float
    height: float  # to the top of the cap


def bottle_geometry(spec: ObjectSpec) -> BottleGeometry:
    sx, sy, sz = (float(v) for v in spec.size)
    cap_d = float(spec.extra.get("cap_diameter", 0.6 * min(sx, sy)))
    cap_h = float(spec.extra.get("cap_height", 0.12 * sz))
    neck = 0.03
    return BottleGeometry(0.5 * min(sx, sy), 0.5 * cap_d, sz - cap_h - neck, sz - cap_h, cap_h, sz)


def _spawn_bottle(
    client: int,
    spec: ObjectSpec,
    pos: tuple[float, float, float],
    quat: tuple[float, ...],
    rgba: list[float],
    open_bottle: bool,
    content: int,
    keyed: bool = False,
) -> SimObject:
    g = bottle_geometry(spec)
    w = BOTTLE_WALL
    # pybullet keeps at most 16 shapes per link: the shell is the base (bottom + wall [+ fins]), the
    # shoulder and neck a second link on a fixed joint, then the thread's slider and the cap.
    shell: list[Part] = [(p.GEOM_CYLINDER, {"radius": g.radius, "height": w}, (0, 0, w / 2), _UP)]
    shell += _ring(g.radius - w, g.radius, w, g.shoulder_z, 12)
    if keyed:
        shell += [_fin(g.radius, a) for a in (0.0, math.pi)]
    neck_z = g.shoulder_z  # the neck link's frame sits on the shoulder, on the axis
    # A conical shoulder (a funnel towards the neck), so that tilted content runs out of the mouth.
    rise = (g.radius - g.neck_radius) * math.tan(SHOULDER_SLOPE)
    neck = _cone(g.neck_radius - w, g.radius, 0.0, rise, w, 8)
    neck += [
        _shift(part, -neck_z)
        for part in _ring(g.neck_radius - w, g.neck_radius, neck_z + rise, g.neck_top, 8)
    ]
    col = collision_array(client, shell)
    vis_parts: list[Part] = [
        (p.GEOM_CYLINDER, {"radius": g.radius, "height": g.shoulder_z}, (0, 0, g.shoulder_z / 2), _UP)
    ]
    if keyed:
        vis_parts += [_fin(g.radius, a) for a in (0.0, math.pi)]
    vis = visual_array(client, vis_parts, rgba)
    neck_col = collision_array(client, neck)
    neck_vis = visual_array(
        client,
        [
            (
                p.GEOM_CYLINDER,
                {"radius": g.neck_radius, "height": g.neck_top - g.shoulder_z},
                (0, 0, 0.5 * (g.neck_top - g.shoulder_z)),
                _UP,
            )
        ],
        rgba,
    )
    cap_mass = float(spec.mass) * 0.05
    masses = [float(spec.mass) * 0.05]
    cols, viss, poss, parents, types = [neck_col], [neck_vis], [(0.0, 0.0, neck_z)], [0], [p.JOINT_FIXED]
    if not open_bottle:
        # The thread's slider: no shape, a token mass (pybullet wants one on a moving link).
        cols.append(-1)
        viss.append(-1)
        poss.append((0.0, 0.0, g.neck_top - neck_z + g.cap_height / 2))
        masses.append(1e-4)
        parents.append(1)
        types.append(p.JOINT_PRISMATIC)
        cols.append(_cap_collision(client, g))
        viss.append(_cap_visual(client, g))
        poss.append((0.0, 0.0, 0.0))
        masses.append(cap_mass)
        parents.append(2)
        types.append(p.JOINT_REVOLUTE)
    n = len(cols)
    body = p.createMultiBody(
        float(spec.mass) - sum(masses),
        col,
        vis,
        basePosition=pos,
        baseOrientation=quat,
        linkMasses=masses,
        linkCollisionShapeIndices=cols,
        linkVisualShapeIndices=viss,
        linkPositions=poss,
        linkOrientations=[_UP] * n,
        linkInertialFramePositions=[(0, 0, 0)] * n,
        linkInertialFrameOrientations=[_UP] * n,
        linkParentIndices=parents,
        linkJointTypes=types,
        linkJointAxis=[(0, 0, 1)] * n,
        physicsClientId=client,
    )
    for link in range(-1, n):  # it stands: only the cap (link 2) turns on what it touches
        _grippy(client, body, link, rolls=link == 2)
    sim = SimObject(spec, body)
    if not open_bottle:
        sim.cap_joint = 2
        sim.thread = Thread(client, body, slider=1, cap=2, geometry=g, cap_mass=cap_mass)
        sim.thread.engage()
    if keyed:
        sim.holder = _holder(client, g, pos, quat)
    if content:
        sim.content = _fill(client, body, g, content)
    return sim


def _fin(radius: float, angle: float) -> Part:
    """A key on the bottle's foot, radially out at `angle`, that sits in a slot of the holder."""
    r = radius + FIN_LENGTH / 2 - 0.001
    return _box(r * math.cos(angle), r * math.sin(angle), 0.011, FIN_LENGTH + 0.002, FIN_WIDTH, 0.018, angle)


def holder_radius(g: BottleGeometry) -> float:
    """The outer radius of a bottle's holder (m): room for the fins and a wall round them."""
    return g.radius + FIN_LENGTH + 0.008


def _holder(client: int, g: BottleGeometry, pos: tuple[float, ...], quat: tuple[float, ...]) -> int:
    """A fixed ring round the bottle's foot with two slots (where its fins are): a cell fixture,
    loose enough that a bottle put back a few millimetres or degrees off still drops in."""
    n = 16
    r_in = g.radius + HOLDER_GAP
    r_out = holder_radius(g)
    # The ring's boxes next to a slot would narrow it where the fin enters: those go, and each slot
    # is two cheeks parallel to the fin, FIN_WIDTH + 2 * SLOT_CLEARANCE apart.
    slot_segments = {0, 1, n - 1, n // 2 - 1, n // 2, n // 2 + 1}
    parts = [
        part for k, part in enumerate(_ring(r_in, r_out, 0.0, HOLDER_HEIGHT, n)) if k not in slot_segments
    ]
    cheek = 0.024  # m across: it meets the next ring box
    for angle in (0.0, math.pi):
        c, s = math.cos(angle), math.sin(angle)
        for side in (-1.0, 1.0):
            along = 0.5 * (r_in + r_out)
            across = side * (FIN_WIDTH / 2 + SLOT_CLEARANCE + cheek / 2)
            parts.append(
                _box(
                    along * c - across * s,
                    along * s + across * c,
                    HOLDER_HEIGHT / 2,
                    r_out - r_in,
                    cheek,
                    HOLDER_HEIGHT,
                    angle,
                )
            )
    col = collision_array(client, parts)
    vis = visual_array(client, parts, [0.35, 0.35, 0.38, 1.0])
    body = p.createMultiBody(0.0, col, vis, basePosition=pos, baseOrientation=quat, physicsClientId=client)
    p.changeDynamics(body, -1, lateralFriction=0.6, physicsClientId=client)
    return body


def _cap_collision(client: int, g: BottleGeometry) -> int:
    return p.createCollisionShape(
        p.GEOM_CYLINDER, radius=g.neck_radius, height=g.cap_height, physicsClientId=client
    )


def _cap_visual(client: int, g: BottleGeometry, alpha: float = 1.0) -> int:
    return p.createVisualShape(
        p.GEOM_CYLINDER,
        radius=g.neck_radius,
        length=g.cap_height,
        rgbaColor=[0.9, 0.9, 0.9, alpha],
        physicsClientId=client,
    )


@dataclass
class Thread:
    """A cap's screw thread: friction on the cap's turn, the rise that goes with it, the release."""

    client: int
    body: int
    slider: int
    cap: int
    geometry: BottleGeometry
    cap_mass: float
    free_cap: int | None = None

    def engage(self) -> None:
        # No stop; and an inertia of 1e-3 kg*m^2 about the axis (a 17 g cap has 3e-6): pybullet's
        # solver lets a motor on so light a link give way to the pads' contacts (a 5 N*m thread
        # turned like a 0.01 N*m one); heavier, the pads slip at their friction limit as they should.
        p.changeDynamics(
            self.body,
            self.cap,
            jointLowerLimit=1.0,
            jointUpperLimit=-1.0,
            localInertiaDiagonal=[CAP_INERTIA] * 3,
            physicsClientId=self.client,
        )
        # The thread's friction: a velocity motor at rest with a small torque the cap must beat.
        p.setJointMotorControl2(
            self.body,
            self.cap,
            p.VELOCITY_CONTROL,
            targetVelocity=0.0,
            force=CAP_THREAD_TORQUE,
            physicsClientId=self.client,
        )
        self.update()

    @property
    def free_angle(self) -> float:
        return 2.0 * math.pi * CAP_FREE_TURNS

    def update(self) -> None:
        """Keep the slider on the helix; let the cap go once it has turned far enough."""
        if self.free_cap is not None:
            return
        angle = float(p.getJointState(self.body, self.cap, physicsClientId=self.client)[0])
        if angle >= self.free_angle:
            self.release()
            return
        # Screwing in past closed is the seat: the helix does not go below it.
        rise = CAP_PITCH * max(angle, 0.0) / (2.0 * math.pi)
        p.setJointMotorControl2(
            self.body,
            self.slider,
            p.POSITION_CONTROL,
            targetPosition=rise,
            force=THREAD_SERVO_FORCE,
            physicsClientId=self.client,
        )

    def release(self) -> None:
        """The thread lets go: a free cap body replaces the cap link where it is, as it moves."""
        state = p.getLinkState(
            self.body,
            self.cap,
            computeLinkVelocity=1,
            computeForwardKinematics=1,
            physicsClientId=self.client,
        )
        pos, quat, lin, ang = state[4], state[5], state[6], state[7]
        p.setCollisionFilterGroupMask(self.body, self.cap, 0, 0, physicsClientId=self.client)
        p.changeVisualShape(self.body, self.cap, rgbaColor=[0, 0, 0, 0], physicsClientId=self.client)
        p.setJointMotorControl2(
            self.body,
            self.cap,
            p.VELOCITY_CONTROL,
            targetVelocity=0.0,
            force=0.0,
            physicsClientId=self.client,
        )
        g = self.geometry
        cap = p.createMultiBody(
            self.cap_mass,
            _cap_collision(self.client, g),
            _cap_visual(self.client, g),
            basePosition=pos,
            baseOrientation=quat,
            physicsClientId=self.client,
        )
        p.resetBaseVelocity(cap, lin, ang, physicsClientId=self.client)
        _grippy(self.client, cap, -1)
        self.free_cap = cap


def _fill(client: int, bottle: int, g: BottleGeometry, n: int) -> list[int]:
    """Stack n content spheres inside the bottle body, a few per layer."""
    pos, quat = p.getBasePositionAndOrientation(bottle, physicsClientId=client)
    col = p.createCollisionShape(p.GEOM_SPHERE, radius=CONTENT_RADIUS, physicsClientId=client)
    vis = p.createVisualShape(
        p.GEOM_SPHERE, radius=CONTENT_RADIUS, rgbaColor=[0.2, 0.5, 1.0, 1.0], physicsClientId=client
    )
    inner = g.radius - BOTTLE_WALL - CONTENT_RADIUS - 0.001
    per_layer = 6
    spheres = []
    for k in range(n):
        layer, slot = divmod(k, per_layer)
        a = 2 * math.pi * slot / per_layer + 0.4 * layer
        local = (
            0.6 * inner * math.cos(a),
            0.6 * inner * math.sin(a),
            BOTTLE_WALL + CONTENT_RADIUS + 0.001 + layer * (2 * CONTENT_RADIUS + 0.001),
        )
        world, _ = p.multiplyTransforms(pos, quat, local, _UP)
        body = p.createMultiBody(
            CONTENT_MASS, col, vis, basePosition=world, useMaximalCoordinates=True, physicsClientId=client
        )
        p.changeDynamics(
            body, -1, lateralFriction=0.3, rollingFriction=0.0005, restitution=0.0, physicsClientId=client
        )
        # Content never meets content: the costly pairs go, it still collides with the bottle,
        # the container and the table (every other body keeps the default group and mask).
        p.setCollisionFilterGroupMask(
            body, -1, CONTENT_GROUP, ~CONTENT_GROUP & 0xFFFF, physicsClientId=client
        )
        p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_ENABLE_SLEEPING, physicsClientId=client)
        spheres.append(body)
    return spheres


def teleport(client: int, body: int, xyz: Sequence[float], quat: Sequence[float]) -> None:
    """Put a body at a pose, at rest and awake: a sleeping body moved by a reset stays asleep
    where it is put, in mid-air too."""
    p.resetBasePositionAndOrientation(body, list(xyz), list(quat), physicsClientId=client)
    p.resetBaseVelocity(body, (0, 0, 0), (0, 0, 0), physicsClientId=client)
    p.changeDynamics(body, -1, activationState=p.ACTIVATION_STATE_WAKE_UP, physicsClientId=client)


def cap_angle(client: int, obj: SimObject) -> float:
    """How far the cap has turned from its start (rad, signed); 0 for a bottle without a cap."""
    if obj.cap_joint is None:
        return 0.0
    return float(p.getJointState(obj.body, obj.cap_joint, physicsClientId=client)[0])
