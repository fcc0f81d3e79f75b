"""Localizer: place callouts with a throttled lookup, lost after a silence, back with a pose."""

from __future__ import annotations

from isana.localization.localizer import Localizer
from isana.types import NS_PER_S, Pose

LOBBY = Pose(17.5, 3.0, 0.0, 1)


def test_the_first_pose_names_the_place_and_stamps_the_pose(demo_map):
    loc = Localizer(demo_map)
    located = loc.locate(LOBBY, 5)
    assert located.pose.stamp_ns == 5 and not located.back
    assert any(a.text.startswith("You are in the Lobby") for a in located.callouts)
    assert all(a.stamp_ns == 5 for a in located.callouts)


def test_lookups_are_throttled_unless_the_user_moves(demo_map):
    loc = Localizer(demo_map, place_period_s=0.2)
    loc.locate(LOBBY, 0)
    assert not loc._lookup_due(Pose(17.5, 3.0, 0.0, 1, stamp_ns=NS_PER_S // 30))
    assert loc._lookup_due(Pose(17.9, 3.0, 0.0, 1, stamp_ns=NS_PER_S // 15))


def test_lost_only_while_navigating_once_and_back_with_the_next_pose(demo_map):
    loc = Localizer(demo_map, lost_after_s=2.0)
    loc.start(LOBBY, 0)
    assert not loc.check_lost(3 * NS_PER_S, navigating=False)
    assert not loc.check_lost(NS_PER_S, navigating=True)
    assert loc.check_lost(3 * NS_PER_S, navigating=True)
    assert not loc.check_lost(4 * NS_PER_S, navigating=True)  # said once
    assert loc.locate(LOBBY, 5 * NS_PER_S).back
    assert not loc.locate(LOBBY, 6 * NS_PER_S).back


def test_without_a_map_there_are_no_places():
    loc = Localizer(None)
    assert loc.places is None and loc.locate(LOBBY, 0).callouts == ()
