"""place: above the destination (a free spot on a box's floor, robot.skills.packing, else on top of
what it already holds; the person's palm; or back where it was picked for `table`, though beside
its holder a bottle the robot knows from its camera only), lower, open, retreat. An elongated
object's long axis is turned along the container's, a round one's fingers go lengthwise. The TCP
goes where the object's centre lands where wanted: an object held off its centre (a box by its
wall) is set down where it should be, not where the fingers are."""

from __future__ import annotations

import math

import numpy as np

from robot.objects import SimObject, bottle_geometry, holder_radius
from robot.scenes import WORK_AREA, ObjectPose, push_direction, top_grasp_tcp
from robot.skills.grasps import (
    APPROACH,
    CONTAINER_SHAPES,
    ROUND_SHAPES,
    Held,
    around,
    place_yaws,
    side_grasp_tcp,
)
from robot.skills.motions import Motions
from robot.skills.packing import Item, Rect, Spot, box_grasp_zone, spot_in_box
from robot.skills.result import SkillFailed, SkillStatus
from robot.skills.spots import clear_spots

DROP_CLEARANCE = 0.006  # m between the fingertips and the rim when an item is let fall into a box
FINGERTIP_BELOW_TCP = 0.015  # m (robot.arm: the TCP sits 15 mm above the fingertips)
LET_GO_ABOVE = 0.012  # m above its floor where a held object's bottom is when the hand opens
RELEASE_INSIDE = 0.016  # m the fingers open beyond the held object to let it go (robot.skills.packing)
RELEASE_ABOVE_RIM = 0.04  # m: the same, when it is let fall into a box from above the rim
DROP_HIGHER = 0.02  # m: the second height to let an item fall from, when the first brushes the pile
HOLDER_SET_DOWN = 0.002  # m above the table where a bottle is let go in its holder
BESIDE_HOLDER = 0.01  # m between a holder and a bottle stood beside it


def place(m: Motions, name: str, dest: str) -> None:
    held = m.holding(name)
    obj = m.object(name)
    drop_floor: float | None = None  # the floor that lets it fall from just above a box's rim
    palm = False
    if dest == "table":
        target = held.picked_from
        floor, yaw_goal = 0.0, None
    else:
        box = m.object(dest)
        target = m.pose(dest)
        if box.spec.shape == "zone" and box.surface_z is not None:  # the person's palm held out
            # across the hand if the arm can: laid along it, a long thing's end meets the forearm
            # rising to the shoulder and tips it off the palm
            floor, yaw_goal = box.surface_z, target.theta + math.pi / 2
            palm = True
        elif box.spec.shape == "zone":  # a patch on the table
            floor, yaw_goal = 0.0, None
        elif box.spec.shape in CONTAINER_SHAPES:
            yaw_goal = target.theta
            wall = float(box.spec.extra.get("wall", 0.006))
            boxed = box.spec.shape == "open-box"
            spot = _spot_in_box(m, box, obj, target) if boxed else None
            if spot is not None:
                target = _in_world(target, spot)
                rim = float(m.world.pose(dest)[0][2]) + box.spec.height
                drop_floor = max(
                    wall, rim + DROP_CLEARANCE + FINGERTIP_BELOW_TCP - held.z_offset - LET_GO_ABOVE
                )
                # On the floor beside what is there; or let go with the fingertips just above the rim.
                floor = drop_floor if spot.let_fall else wall
            else:  # no room on the floor: on whatever the container already holds
                floor = max(wall, m.contents_top(box, held.name))
        else:  # on top of another object
            floor, yaw_goal = box.spec.height, None
    if held.side:
        back = dest == "table"  # where it was taken from: into its holder if it has one
        if back and obj.holder is not None and m.world_is_model:
            beside = _beside_holder(m, held, obj)
            if beside is not None:
                target, back = beside, False
        # Back into its holder, a bottle goes down until it all but stands: let fall from higher
        # and tipped by the opening fingers, it jams on the ring's edge.
        keyed = back and obj.holder is not None
        lift = HOLDER_SET_DOWN if keyed else LET_GO_ABOVE
        _place_side(m, held, obj, dest, target, floor + lift + held.z_offset, back)
        return
    spec = m.world.objects[held.name].spec
    tool_yaws = place_yaws(held, spec, yaw_goal, m.tcp())
    # Let go just enough (inside a box the fingers must stay clear of its walls), or, above the
    # rim, wide: fingers that part slowly drag a falling thing sideways. When no way down to the
    # floor is free (the fingers would brush what lies there), it is let fall from above the rim.
    # On the palm, where the arm cannot lay it across the hand, it goes down as the wrist is.
    tries = [(floor, tool_yaws)]
    if drop_floor is not None:  # and if even that would brush what lies there, from higher still
        tries += [(level, tool_yaws) for level in (drop_floor, drop_floor + DROP_HIGHER) if level != floor]
    if palm:
        tries.append((floor, place_yaws(held, spec, None, m.tcp())))
    for k, (level, yaws) in enumerate(tries):
        release_z = level + LET_GO_ABOVE + held.z_offset
        try:
            yaw = _lower(m, held, name, dest, target, yaws, release_z)
            break
        except SkillFailed as exc:
            if exc.status is SkillStatus.BLOCKED or k == len(tries) - 1:
                raise
    dropped = drop_floor is not None and level >= drop_floor
    m.let_go(held, RELEASE_ABOVE_RIM if dropped else RELEASE_INSIDE)
    T = m.tcp()
    allowed = {(m.arm.body, obj.body), (m.arm.body, m.world.table)}
    if dest != "table":
        allowed.add((m.arm.body, m.object(dest).body))
    away = m.checker(allowed=allowed, margin=0.003)
    m.line(
        top_grasp_tcp(T[0, 3], T[1, 3], release_z + APPROACH, yaw), away, f"retreat from {dest}", speed=0.5
    )


def _lower(
    m: Motions,
    held: Held,
    name: str,
    dest: str,
    target: ObjectPose,
    tool_yaws: list[float],
    release_z: float,
) -> float:
    """Carry the held object above `target` and lower it to `release_z`; the tool yaw it went down at."""
    carry = m.checker(attached=held)
    poses = [_tcp_for(held, target.x, target.y, release_z + APPROACH, yaw) for yaw in tool_yaws]
    allowed = {(held.body, m.world.table)}
    if dest != "table":
        allowed.add((held.body, m.object(dest).body))
        allowed |= {(held.body, b) for b in m.contents(m.object(dest), held.name)}
    lower = m.checker(attached=held, allowed=allowed, margin=0.004)
    options = list(zip(tool_yaws, poses, strict=True))
    tried: SkillFailed | None = None
    while options:  # the straight way down may be blocked from one arm pose: then from another
        T_above = m.go_to([P for _, P in options], carry, f"carry {name} to {dest}")
        yaw = next(y for y, P in options if P is T_above)
        m.check_in_hand(held, f"carrying {name} to {dest}")
        T_low = T_above.copy()
        T_low[2, 3] = release_z
        try:
            m.line(T_low, lower, f"lower {name} into {dest}", speed=0.4)
            return yaw
        except SkillFailed as exc:
            if exc.status is SkillStatus.BLOCKED:  # it moved and hit something: not a planning matter
                raise
            tried = exc
            options = [(y, P) for y, P in options if P is not T_above]
    assert tried is not None
    raise tried


def _tcp_for(held: Held, x: float, y: float, z: float, yaw: float) -> np.ndarray:
    """The top-down TCP pose at height z and tool yaw that puts the held object's centre over (x, y)."""
    T = top_grasp_tcp(x, y, z, yaw)
    offset = (T @ held.tcp_to_object)[:2, 3] - T[:2, 3]
    return top_grasp_tcp(x - float(offset[0]), y - float(offset[1]), z, yaw)


def _spot_in_box(m: Motions, box: SimObject, obj: SimObject, at: ObjectPose) -> Spot | None:
    """A free spot on the box's floor for `obj`, in the box's frame, laid along the box as place lays it."""
    wall = float(box.spec.extra.get("wall", 0.006))
    inner = (box.spec.size[0] / 2 - wall, box.spec.size[1] / 2 - wall)
    by_body = {o.body: o for o in m.world.objects.values()}
    occupied = [_footprint(m, body, by_body.get(body), at) for body in m.contents(box, obj.name)]
    sx, sy = float(obj.spec.size[0]), float(obj.spec.size[1])
    if obj.spec.shape in ROUND_SHAPES:  # fingers along the box's length (place_yaws)
        item = Item(0.5 * min(sx, sy), 0.5 * min(sx, sy), "x")
    else:  # the long axis along the box's, the fingers across it
        item = Item(sx / 2, sy / 2, "y")
    keep_clear = box_grasp_zone(*inner) if box.spec.shape == "open-box" else []
    return spot_in_box(inner[0], inner[1], occupied, item, keep_clear)


def _footprint(m: Motions, body: int, obj: SimObject | None, box: ObjectPose) -> Rect:
    """What a body lying in the box covers, in the box's frame: a catalog object's own footprint
    turned by its yaw (a sphere's circle, a rectangle's turned bounds), else its world bounds'."""
    c, s = math.cos(box.theta), math.sin(box.theta)

    def local(wx: float, wy: float) -> tuple[float, float]:
        dx, dy = wx - box.x, wy - box.y
        return c * dx + s * dy, -s * dx + c * dy

    if obj is not None:
        pos, yaw = m.world.pose(obj.name)
        x, y = local(float(pos[0]), float(pos[1]))
        sx, sy = float(obj.spec.size[0]) / 2, float(obj.spec.size[1]) / 2
        if obj.spec.shape in ROUND_SHAPES:
            r = min(sx, sy)
            return Rect(x, y, r, r)
        return Rect.turned(x, y, sx, sy, yaw - box.theta)
    lo, hi = m.body_box(body)
    corners = [local(float(wx), float(wy)) for wx in (lo[0], hi[0]) for wy in (lo[1], hi[1])]
    xs, ys = [p[0] for p in corners], [p[1] for p in corners]
    return Rect(
        (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2, (max(xs) - min(xs)) / 2, (max(ys) - min(ys)) / 2
    )


def _in_world(box: ObjectPose, spot: Spot) -> ObjectPose:
    """The box's pose moved to a spot given in its own frame (x along its length)."""
    c, s = math.cos(box.theta), math.sin(box.theta)
    lx, ly = spot.x, spot.y
    return ObjectPose(box.cls, box.x + c * lx - s * ly, box.y + s * lx + c * ly, box.theta)


def _undo_slip(m: Motions, held: Held, grasp_tcp: np.ndarray, stand: np.ndarray | None = None) -> np.ndarray:
    """The grasp pose moved on the table so that the object lands at `stand` (by default where it
    was picked), though it turned about its axis or slid between the pads since (a bottle does as
    it pours): back into its holder, fins 4 degrees off the slots sit on the ring and the bottle
    falls over (complex-2 seed 7)."""
    in_hand = np.linalg.inv(m.tcp()) @ m.poses.matrix(held.name)
    if stand is None:
        stand = grasp_tcp @ held.tcp_to_object  # where it stood when picked
    lands = grasp_tcp @ in_hand  # where it would stand now from the same grasp pose
    turn = _yaw_between(stand, lands)
    c, s = math.cos(turn), math.sin(turn)
    fix = np.eye(4)
    fix[:2, :2] = [[c, -s], [s, c]]
    fix[:2, 3] = stand[:2, 3] - fix[:2, :2] @ lands[:2, 3]  # turn about the landing centre onto the stand
    return fix @ grasp_tcp


def _seats(held: Held, seat: np.ndarray) -> list[np.ndarray]:
    """Where a bottle goes back into its holder, best first: the slots' middle by the half turn
    nearer to how it stood (two fins, two slots; rotate's torque leaves the fins leaning on a cheek,
    3.6 degrees off in complex-2 seed 3, and put back so it sat on the ring), the other half turn,
    then as it stood when picked (when the arm's way down to the middle grazes something)."""
    assert held.grasp_tcp is not None
    stood = held.grasp_tcp @ held.tcp_to_object
    turned = seat @ np.diag([-1.0, -1.0, 1.0, 1.0])
    return [*sorted((seat, turned), key=lambda s: abs(_yaw_between(s, stood))), stood]


def _yaw_between(a: np.ndarray, b: np.ndarray) -> float:
    """How far frame a is turned from frame b about the vertical, in (-pi, pi]."""
    turn = math.atan2(a[1, 0], a[0, 0]) - math.atan2(b[1, 0], b[0, 0])
    return (turn + math.pi) % (2 * math.pi) - math.pi


def _beside_holder(m: Motions, held: Held, obj: SimObject) -> ObjectPose | None:
    """Where a bottle the robot's model holds is stood on the table instead of in its holder: a
    clear spot beside it (None when there is none). Back in the holder its fins must meet the slots
    within 2-3 mm, and the robot cannot tell where the bottle sits in its hand after a pour: the
    model's slip is not the real one, and no camera sees the hand's. In complex-2's camera trials
    the real bottle slid 1-11 mm and tipped up to 5 degrees between the pads, and 3 of 10 put back
    leant on the ring."""
    g = bottle_geometry(obj.spec)
    at = held.picked_from
    circles = []
    if obj.cap_body is not None:
        cap = m.body_matrix(obj.cap_body)
        circles.append((float(cap[0, 3]), float(cap[1, 3]), g.neck_radius))
    room = obj.spec.footprint_radius
    spots = clear_spots(
        m, at.x, at.y, holder_radius(g) + room + BESIDE_HOLDER, room, WORK_AREA, [obj.name], circles
    )
    return ObjectPose(at.cls, *spots[0], at.theta) if spots else None


def _place_side(
    m: Motions,
    held: Held,
    obj: SimObject,
    dest: str,
    target: ObjectPose,
    release_z: float,
    back: bool,
) -> None:
    """Set an object held from the side down upright at the target (`back`: where it was taken
    from, the hand as it took it), let go, back off."""
    name = held.name
    in_order = False  # else the arm pose nearest in joint space first
    if back and held.grasp_tcp is not None:
        seat = m.world.holder_matrix(name)
        if seat is None or m.world_is_model:  # the model's holder is turned as no camera could see
            candidates = [held.grasp_tcp.copy()]
        else:  # best first: the nearest arm pose went back as it stood, 3.7 degrees off (seed 5)
            candidates = [_undo_slip(m, held, held.grasp_tcp, s) for s in _seats(held, seat)]
            in_order = True
        for goal in candidates:
            goal[2, 3] = release_z + APPROACH * 0.8
    else:
        candidates = []
        up = bool(held.grasp_tcp is not None and held.grasp_tcp[2, 0] > 0)
        for a in around(push_direction(target.x, target.y)):
            a3 = np.array([a[0], a[1], 0.0])
            candidates.append(
                side_grasp_tcp(np.array([target.x, target.y, release_z + APPROACH * 0.8]), a3, up)
            )
    allowed = {(held.body, m.world.table)}
    if dest != "table":
        allowed.add((held.body, m.object(dest).body))
    down = m.checker(attached=held, allowed=allowed, margin=0.004)
    while True:  # the straight way down may be blocked from one arm pose: then from the next
        T = candidates[0]
        try:
            T = m.go_to(
                candidates[:1] if in_order else candidates,
                m.checker(attached=held),
                f"carry {name} to {dest}",
            )
            m.check_in_hand(held, f"carrying {name} to {dest}")
            T_down = T.copy()
            T_down[2, 3] = release_z
            m.line(T_down, down, f"set {name} down", speed=0.4)
            break
        except SkillFailed as exc:
            candidates = [P for P in candidates if P is not T]
            if exc.status in (SkillStatus.BLOCKED, SkillStatus.GRASP_LOST) or not candidates:
                raise  # it moved and hit something, or the object is gone
    m.let_go(held, 0.03)
    away = m.checker(allowed={(m.arm.body, obj.body), (m.arm.body, m.world.table)}, margin=0.003)
    T = m.tcp()
    # Back and up; where that brushes something (the person's arm beside a holder, complex-2 seed
    # 35), straight up: the open fingers clear the shoulder and the neck, narrower than the body.
    ways = [-APPROACH * T[:3, 2] + np.array([0.0, 0.0, 0.05]), np.array([0.0, 0.0, 0.12])]
    for k, way in enumerate(ways):
        T_back = T.copy()
        T_back[:3, 3] += way
        try:
            m.line(T_back, away, f"back off from {name}", speed=0.5)
            return
        except SkillFailed as exc:
            if exc.status is SkillStatus.BLOCKED or k == len(ways) - 1:
                raise
