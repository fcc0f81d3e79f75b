"""Alerts: critical and warning obstacles with a repeat limit, battery once per drop."""

from __future__ import annotations

from isana.guidance.alerts import Alerts, spoken
from isana.guidance.navigator import NavigatorSettings
from isana.guidance.wording import Wording, say
from isana.records import AlertRecord, Say
from isana.types import NS_PER_S, Obstacle, Priority

WORDS = Wording()


def box(x_m: float, z_m: float) -> Obstacle:
    return Obstacle(x_m=x_m, z_m=z_m, width_m=0.4, length_m=0.4, bottom_m=0, top_m=1, head_level=False)


def texts(events):
    return [e.body.announcement.text for e in events if isinstance(e.body, Say)]


def test_close_ahead_is_critical_aside_is_a_warning_and_neither_repeats_at_once():
    alerts = Alerts(NavigatorSettings())
    events = alerts.obstacles([box(0.0, 0.8)], 0, WORDS)
    assert isinstance(events[0].body, AlertRecord) and events[0].body.kind == "obstacle_critical"
    assert texts(events) == ["Stop. Obstacle 1 step ahead."]
    assert alerts.obstacles([box(0.0, 0.8)], NS_PER_S, WORDS) == []
    warn = Alerts(NavigatorSettings()).obstacles([box(1.0, 1.8)], 0, WORDS)
    assert texts(warn) == ["Obstacle at 1 o'clock, 2 steps."]
    assert Alerts(NavigatorSettings()).obstacles([box(3.0, 0.5)], 0, WORDS) == []  # beside


def test_battery_low_is_said_once_per_drop():
    alerts = Alerts(NavigatorSettings(low_battery_fraction=0.15))
    assert texts(alerts.battery(0.1, 0, WORDS)) == ["Battery low: 10 percent."]
    assert alerts.battery(0.09, 1, WORDS) == []
    assert alerts.battery(0.25, 2, WORDS) == [] and not alerts.battery_warned
    assert alerts.battery(0.1, 3, WORDS)


def test_a_place_callout_expires_when_not_said_in_time():
    ann = spoken(say("You are in the Lobby", Priority.LOCATION, 0)).body
    assert isinstance(ann, Say) and ann.announcement.ttl_s == 4.0
