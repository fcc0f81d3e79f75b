"""What the route guide says, worded: the route's description, "how far", the words for a
blocked step, the re-orientation of a user who stands still, and the whole instruction list.
Functions of a :class:`~isana.guidance.route_guide.RouteGuide` (its state stays there)."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import TYPE_CHECKING

from isana.geometry import heading_error_rad as _heading_error
from isana.guidance.route_parts import capital, leg_len, turn_at, way
from isana.guidance.speech_queue import estimate_duration_s
from isana.types import Announcement, Pose, Priority

if TYPE_CHECKING:
    from isana.guidance.route_guide import RouteGuide

__all__ = ["blocked_announcement", "describe_route", "how_far_text", "instructions_for",
           "leg_instruction", "near_door", "reminders", "reorient"]

_STRAIGHT_RAD = math.radians(15.0)


def describe_route(guide: RouteGuide, pose: Pose | None = None) -> list[Announcement]:
    """What to say when the route starts: the overview, then the first instruction.

    With ``pose`` the first instruction is relative to the user's heading ("Turn to 2
    o'clock, then walk 12 steps"); without it, the distance only.
    """
    w, s = guide.words, guide.settings
    stamp = pose.stamp_ns if pose is not None else 0
    out: list[Announcement] = []
    dest = guide._dest_name()
    if guide.route.reason != "start":
        out.append(guide._say(w.text("route.new_route", destination=dest,
                                    waypoints=guide._waypoint_count(guide._parts[0])), stamp,
                             key="overview"))
    else:
        parts = guide._parts
        if len(parts) == 1:
            p = parts[0]
            turns = w.count(guide.route.turns, "route.turn_one", "route.turns", "route.turn_none")
            key = "route.single" if guide.destination else "route.single_unnamed"
            text = w.text(key, destination=dest, waypoints=guide._waypoint_count(p), turns=turns,
                          distance=w.distance(guide.route.length_m, s.units, s.step_m))
            out.append(guide._say(text, stamp, key="overview"))
        else:
            last_level = parts[-1].level
            pieces = [w.text("route.destination_floor", floor=w.floor(last_level))]
            for k, p in enumerate(parts):
                count = guide._waypoint_count(p)
                if k < len(parts) - 1:
                    conn = guide._connector_words(p.connector)
                    if k == 0:
                        first = w.text("route.first_part", waypoints=count, connector=conn)
                        pieces.append(capital(first))
                    elif p.length_m > 0.5:
                        pieces.append(w.text("route.between_part", waypoints=count, connector=conn))
                    pieces.append(w.text("route.middle_part", connector=conn,
                                         floor=w.floor(parts[k + 1].level)))
                else:
                    pieces.append(w.text("route.last_part", waypoints=count, destination=dest))
            out.append(guide._say(" ".join(pieces), stamp, key="overview"))
    out = [replace(a, kind="overview") for a in out]
    if len(guide.route.waypoints) == 1 or guide.route.length_m < 1e-6:
        return [*out, guide._arrive(stamp)]
    # the next action first (docs/SPEECH.md): the overview follows it
    first_words = guide._leg_instruction(0, pose, first=True) if pose is None \
        else guide._noted_leg(0, pose, first=True)
    action = guide._say(first_words, stamp)
    guide._last_text = action.text
    if pose is not None:  # still while hearing it, and while the overview is said after it
        guide._still.reset(pose, guide._length_s(action.text) + sum(guide._length_s(a.text) for a in out))
    return [action, *out]


def how_far_text(guide: RouteGuide, pose: Pose) -> str:
    """How far the destination and the next waypoint are, as one spoken line."""
    w, s = guide.words, guide.settings
    dest = guide._dest_name()
    if guide.arrived:
        return w.text("status.arrived", destination=dest)
    remaining = guide.remaining_m(pose)
    to_go = len(guide.route.waypoints) - guide._next
    text = w.text("status.how_far", destination=capital(dest),
                  distance=w.distance(remaining, s.units, s.step_m),
                  waypoints=w.count(to_go, "route.waypoint_one", "route.waypoints"))
    wp = guide.route.waypoints[guide._next]
    if guide._riding is None and wp.level == pose.level:
        # the way on: the waypoint, or the point to walk to first when a wall is in between
        x, y = guide._way_point(pose, wp)
        d = pose.distance_to(x, y)
        bearing = -_heading_error(pose, x, y) if d > 1e-6 else 0.0
        text += " " + w.text("status.how_far_next", distance=w.distance(d, s.units, s.step_m),
                             direction=w.direction(bearing, s.direction_style))
    return text


def blocked_announcement(guide: RouteGuide, pose: Pose, *, obstacle: bool = False) -> Announcement | None:
    """A step the walls stopped: a short word and the way on ("Wall. Door at 2 o'clock, 3
    steps."), at most once a second; ``None`` when arrived, riding or said a moment ago."""
    if guide.arrived or guide._riding is not None or guide.next_waypoint is None:
        return None
    if pose.stamp_ns - guide._blocked_ns < 1_000_000_000:
        return None
    guide._blocked_ns = pose.stamp_ns
    w = guide.words
    wp = guide.route.waypoints[guide._next]
    if wp.level != pose.level:
        return None
    x, y = guide._way_point(pose, wp)
    last, guide._blocked_at = guide._blocked_at, pose
    if last is not None and last.distance_to(pose.x_m, pose.y_m) < 0.15 and guide.smap is not None:
        # the way on led into the wall again here: one step the body can take, toward it
        from isana.guidance.way_out import open_step

        step = open_step(guide.smap.level(pose.level), (pose.x_m, pose.y_m), pose.yaw_rad, (x, y))
        x, y = step if step is not None else (x, y)
    word = w.text("blocked.obstacle" if obstacle else "blocked.wall")
    way_text = _way_words(guide, pose, x, y)
    guide._still.reset(pose, guide._length_s(word + " " + way_text))
    text = guide.speak_time.note(f"{word} {way_text}", pose,
                                 lambda p: f"{word} {_way_words(guide, p, x, y)}")
    # the answer to the user's own step: before any unsolicited talk, never cutting an answer
    return Announcement(text, Priority.GUIDANCE, key="blocked", ttl_s=3.0,
                        stamp_ns=pose.stamp_ns, kind="confirm", requested=True,
                        supersedes=("approach", "guidance"))


def _way_words(guide: RouteGuide, pose: Pose, x: float, y: float) -> str:
    """The way on to the point (x, y) from ``pose``: "Door at 2 o'clock, 1 step.", "Turn to 2
    o'clock, then walk 3 steps." or straight ahead."""
    w, s = guide.words, guide.settings
    bearing = -_heading_error(pose, x, y)
    dist = w.distance(pose.distance_to(x, y), s.units, s.step_m)
    if guide._near_door(pose.level, x, y):
        return w.text("blocked.door", where=w.where(bearing, s.direction_style), distance=dist)
    if abs(bearing) < _STRAIGHT_RAD:
        return w.text("blocked.way_ahead", distance=dist)
    return w.text("step.turn_then_walk", turn=w.turn(bearing, s.direction_style), distance=dist)


def reorient(guide: RouteGuide, pose: Pose) -> Announcement:
    """For a user who has stood still too long: which way to walk from here, around a wall
    or a jamb in the way when the waypoint is not in clear sight (worded again when it starts)."""
    def again(p: Pose) -> str | None:
        if guide.arrived or guide._riding is not None or guide.next_waypoint is None \
                or guide.next_waypoint.level != p.level:
            return None
        return _reorient_words(guide, p)

    return guide._say(guide.speak_time.note(_reorient_words(guide, pose), pose, again), pose.stamp_ns)


def _reorient_words(guide: RouteGuide, pose: Pose) -> str:
    w, s = guide.words, guide.settings
    wp = guide.route.waypoints[guide._next]
    x, y = guide._way_point(pose, wp)
    dist = w.distance(pose.distance_to(x, y), s.units, s.step_m)
    bearing = -_heading_error(pose, x, y)
    if abs(bearing) < _STRAIGHT_RAD:
        return w.text("step.ahead_walk", distance=dist)
    return w.text("step.turn_then_walk", turn=w.turn(bearing, s.direction_style), distance=dist)


def near_door(guide: RouteGuide, level: int, x_m: float, y_m: float) -> bool:
    if guide.smap is None:
        return False
    try:
        doors = guide.smap.level(level).doors
    except KeyError:
        return False
    return any(math.hypot(d.x_m - x_m, d.y_m - y_m) <= max(0.8, d.width_m) for d in doors)


def reminders(guide: RouteGuide, pose: Pose) -> list[Announcement]:
    w, s = guide.words, guide.settings
    wps = guide.route.waypoints
    wp = wps[guide._next]
    d = pose.distance_to(wp.x_m, wp.y_m)
    leg = leg_len(wps, guide._next - 1) if guide._next > 0 else d
    speed = guide._pace.speed_mps
    # said early enough to end before the point: lead = pace x (utterance + a margin)
    lead_m = s.waypoint_reach_m + speed * (estimate_duration_s("In 10 steps, turn to 10 o'clock.",
                                                               s.words_per_minute) + 0.5)
    due = [t for t in sorted(s.announce_distances_m, reverse=True)
           if t not in guide._reminded and d <= max(t, lead_m) and leg >= 1.5 * t]
    if not due:
        return []
    # a reminder that would fall within one utterance's walk of this one is not said again
    guide._reminded.update(t for t in s.announce_distances_m
                          if t >= due[-1] or max(t, lead_m) >= d - lead_m)
    dist = w.distance(d, s.units, s.step_m)
    if guide._next == len(wps) - 1:
        text = w.text("step.approach_arrival", distance=dist, destination=guide._dest_name())
    elif wps[guide._next + 1].level != wp.level:
        text = w.text("step.approach_connector", distance=dist,
                      connector=guide._connector_words(guide._connector_after(guide._next)))
    else:
        after = wps[guide._next + 1]
        turn = turn_at(wps[guide._next - 1], wp, after) if guide._next > 0 else 0.0
        if abs(turn) < _STRAIGHT_RAD:
            return []
        soon = w.turn(-turn, s.direction_style, soon=True)
        text = w.text("step.approach_turn", distance=dist, soon=soon)
    # dropped rather than said after the point: it must start while it can still end in time
    ttl_s = min(s.approach_ttl_s, (d - s.waypoint_reach_m) / speed
                - estimate_duration_s(text, s.words_per_minute))
    if ttl_s < 0:
        return []
    return [Announcement(text, Priority.GUIDANCE, key="approach", ttl_s=ttl_s,
                         stamp_ns=pose.stamp_ns, kind="action")]


def leg_instruction(guide: RouteGuide, index: int, pose: Pose | None, *, first: bool = False) -> str:
    """The instruction for the leg from waypoint ``index`` to ``index + 1``."""
    w, s = guide.words, guide.settings
    wps = guide.route.waypoints
    a, b = wps[index], wps[index + 1]
    if pose is not None and pose.level == a.level:
        # from where the user stands to the leg's end, relative to where the user faces now:
        # walking the words (this direction, this distance) ends at the waypoint
        dist_m = pose.distance_to(b.x_m, b.y_m)
        if dist_m > 1e-6:
            leg_yaw = math.atan2(b.y_m - pose.y_m, b.x_m - pose.x_m)
        elif math.hypot(b.x_m - a.x_m, b.y_m - a.y_m) > 1e-6:
            leg_yaw = math.atan2(b.y_m - a.y_m, b.x_m - a.x_m)
        else:
            leg_yaw = pose.yaw_rad
        bearing = -math.remainder(leg_yaw - pose.yaw_rad, 2 * math.pi)
        known = True
    else:
        dist_m = math.hypot(b.x_m - a.x_m, b.y_m - a.y_m)
        bearing, known = 0.0, False
    dist = w.distance(dist_m, s.units, s.step_m)
    if not known:
        if index + 1 == len(wps) - 1:
            return w.text("step.walk_only", distance=dist, destination=guide._dest_name())
        return w.text("step.walk_first", distance=dist)
    if abs(bearing) < _STRAIGHT_RAD:
        return w.text("step.ahead_walk", distance=dist)
    return w.text("step.turn_then_walk", turn=w.turn(bearing, s.direction_style), distance=dist)


def instructions_for(guide: RouteGuide) -> tuple[str, ...]:
    """Every instruction of a guide's route in order, from its geometry (no pose needed)."""
    w, s = guide.words, guide.settings
    wps = guide.route.waypoints
    out: list[str] = []
    if len(wps) == 1 or guide.route.length_m < 1e-6:
        return (w.text("step.arrived", destination=guide._dest_name()),)
    for k, part in enumerate(guide._parts):
        idx = part.indices
        for j in range(len(idx) - 1):
            i = idx[j]
            a, b = wps[i], wps[i + 1]
            dist = w.distance(math.hypot(b.x_m - a.x_m, b.y_m - a.y_m), s.units, s.step_m)
            prefix = ""
            if j == 0 and k > 0:
                prefix = w.text("step.on_floor", floor=w.floor(part.level)) + " "
            if j == 0:
                if i + 1 == len(wps) - 1 and k == 0:
                    text = w.text("step.walk_only", distance=dist, destination=guide._dest_name())
                else:
                    text = w.text("step.walk_first", distance=dist)
            else:
                turn = turn_at(wps[i - 1], a, b)
                if abs(turn) < _STRAIGHT_RAD:
                    text = w.text("step.ahead_walk", distance=dist)
                else:
                    text = w.text("step.turn_then_walk", turn=w.turn(-turn, s.direction_style), distance=dist)
            out.append(prefix + text)
        if part.connector is not None or k < len(guide._parts) - 1:
            nxt = guide._parts[k + 1].level
            out.append(w.text("step.at_connector", connector=guide._connector_words(part.connector),
                              way=way(w, part.level, nxt), floor=w.floor(nxt)))
    out.append(w.text("step.arrived", destination=guide._dest_name()))
    return tuple(out)
