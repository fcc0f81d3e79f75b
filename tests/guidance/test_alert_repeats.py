"""Obstacle alerts are not said again for the same obstacle while the user comes no nearer
(issue 17: a words-only trainee stood before a chair hearing only "Stop." every 4 s, each one
cutting the way around it)."""

from __future__ import annotations

from isana.guidance.alerts import Alerts
from isana.guidance.navigator import NavigatorSettings
from isana.guidance.wording import Wording
from isana.records import Say
from isana.types import NS_PER_S, Obstacle

WORDS = Wording()


def box(z_m: float, map_x: float = 5.0, map_y: float = 5.0) -> Obstacle:
    return Obstacle(
        x_m=0.0,
        z_m=z_m,
        width_m=0.4,
        length_m=0.4,
        bottom_m=0,
        top_m=1,
        head_level=False,
        map_x_m=map_x,
        map_y_m=map_y,
    )


def said(events) -> list[str]:
    return [e.body.announcement.text for e in events if isinstance(e.body, Say)]


def test_the_same_obstacle_is_not_said_again_while_the_user_comes_no_nearer():
    alerts = Alerts(NavigatorSettings(alert_repeat_s=4.0, alert_hold_s=20.0))
    assert said(alerts.obstacles([box(0.8)], 0, WORDS)) == ["Stop. Obstacle 1 step ahead."]
    for t in (5, 9, 13, 17):  # standing still before it: once is enough
        assert alerts.obstacles([box(0.8)], t * NS_PER_S, WORDS) == []
    # the user stepped toward it: said again
    assert said(alerts.obstacles([box(0.45)], 18 * NS_PER_S, WORDS)) == ["Stop. Obstacle 1 step ahead."]
    # long after, still there: said again once more
    assert alerts.obstacles([box(0.45)], 30 * NS_PER_S, WORDS) == []
    assert said(alerts.obstacles([box(0.45)], 39 * NS_PER_S, WORDS))


def test_another_obstacle_is_said_after_the_repeat_time_and_never_within_it():
    alerts = Alerts(NavigatorSettings(alert_repeat_s=4.0))
    assert said(alerts.obstacles([box(0.8)], 0, WORDS))
    assert alerts.obstacles([box(0.8, map_x=9.0)], 2 * NS_PER_S, WORDS) == []  # within 4 s
    assert said(alerts.obstacles([box(0.8, map_x=9.0)], 5 * NS_PER_S, WORDS))


def test_without_a_map_position_the_distance_alone_decides():
    alerts = Alerts(NavigatorSettings())
    near = Obstacle(x_m=0.0, z_m=0.9, width_m=0.4, length_m=0.4, bottom_m=0, top_m=1, head_level=False)
    assert said(alerts.obstacles([near], 0, WORDS))
    assert alerts.obstacles([near], 5 * NS_PER_S, WORDS) == []
    nearer = Obstacle(x_m=0.0, z_m=0.5, width_m=0.4, length_m=0.4, bottom_m=0, top_m=1, head_level=False)
    assert said(alerts.obstacles([nearer], 6 * NS_PER_S, WORDS))
