"""The Map screen: the floor drawn for sighted instructors, the same facts in words above it."""

from __future__ import annotations

from isana_tui.screens.base import FactScreen

__all__ = ["MapScreen"]

LEGEND = ("Legend: # wall, + door, = furniture, arrow you (pointing where you face), * route, "
          "o obstacle, space free floor.")


class MapScreen(FactScreen):
    """Where you are, the route and the obstacles in words, then the drawing."""

    def build_lines(self) -> list[str]:
        from isana_tui.drawing import draw_level

        session = self.isana.session
        state = session.state
        pose = state.pose
        if session.smap is None:
            return ["Map screen: no map is loaded (open one with --map). Escape goes back.",
                    f"You: x {pose.x_m:.1f} m, y {pose.y_m:.1f} m" if pose else "You: unknown",
                    f"Obstacles seen: {len(state.obstacles)}"]
        level = pose.level if pose else session.smap.levels[0].level
        lines = [f"Map screen, level {level}. Escape goes back.", LEGEND]
        if pose is not None:
            lines.append(f"You: x {pose.x_m:.1f} m, y {pose.y_m:.1f} m, level {pose.level}")
        if state.route is not None:
            lines.append(f"Route: {len(state.route.waypoints)} waypoints, "
                         f"{state.route.length_m:.1f} m")
        lines.append(f"Obstacles seen: {len(state.obstacles)}")
        width = max(20, (self.app.size.width or 80) - 4)
        lines += draw_level(session.smap.level(level), pose=pose, route=state.route,
                            obstacles=state.obstacles, width=width)
        return lines
