"""Text → intent: the grammar source, spoken destination forms, typed and spoken commands."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import isana.intent as intent_module
from isana.errors import InputFileError
from isana.intent import (
    ACTIONS,
    Intent,
    destination_forms,
    load_grammar,
    normalize_text,
    number_forms,
    parse_intent,
    parse_phrase,
)

DEMO = ["101", "102", "112", "601", "602", "609", "612", "620", "Elevator 1", "Lobby", "Restroom",
        "Stair 1", "Water fountain", "Information desk", "Elevator", "Stairs"]


def test_public_names_are_sorted_and_exported():
    assert intent_module.__all__ == sorted(intent_module.__all__)
    for name in intent_module.__all__:
        assert hasattr(intent_module, name)


def test_grammar_has_the_contract_actions_then_the_connector_rides():
    grammar = load_grammar()
    assert tuple(grammar.actions) == ACTIONS
    assert ACTIONS == ("navigate", "where_am_i", "whats_around", "how_far", "repeat", "stop", "cancel",
                       "confirm", "reset", "louder", "quieter", "help", "ride_up", "ride_down")


@pytest.mark.parametrize(("text", "action"), [
    ("yes", "confirm"), ("no", "cancel"), ("isana no", "cancel"), ("no that's wrong", "cancel"),
    ("go upstairs", "ride_up"), ("take the stairs up", "ride_up"), ("ride the elevator up", "ride_up"),
    ("go downstairs", "ride_down"), ("ride the elevator down", "ride_down"),
    ("walk down the stairs", "ride_down"), ("take me down one floor", "ride_down"),
])
def test_answers_and_connector_phrases(text: str, action: str) -> None:
    assert parse_intent(text, ["601", "Stairs", "Elevator"]) == Intent(action)


def test_typed_intents_become_commands_that_need_no_confirmation() -> None:
    from isana.intent.command import intent_command

    cmd = intent_command(Intent("navigate", "601"), source="text", stamp_ns=5, text="go to 601")
    assert (cmd.action, cmd.destination, cmd.source, cmd.stamp_ns, cmd.text) == (
        "navigate", "601", "text", 5, "go to 601")
    assert cmd.confirm_first is False
    assert intent_command(Intent("navigate", "601"), confirm_first=True).confirm_first is True
    assert intent_command(Intent("stop"), confirm_first=True).confirm_first is False  # only a route


def test_a_recognized_destination_becomes_a_command_that_asks_first() -> None:
    from isana.hmi.asr import Recognition, voice_command

    rec = Recognition("go to six oh one", Intent("navigate", "601"), 0.4, confirm_first=True)
    cmd = voice_command(rec, stamp_ns=7)
    assert cmd is not None
    assert (cmd.action, cmd.destination, cmd.source, cmd.confirm_first) == ("navigate", "601", "voice", True)
    assert voice_command(Recognition("", None, 0.1)) is None


def test_confusable_destinations_are_the_ones_a_phone_or_two_apart() -> None:
    from isana.intent.confusion import destination_confusability, edit_distance

    assert edit_distance("kitten", "sitting") == 3
    assert edit_distance((), ("a",)) == 1
    c = destination_confusability(["601", "609", "Lobby", "Cafeteria"])
    assert c.nearest["601"] == "609" and c.is_confusable("601") and c.is_confusable("609")
    assert not c.is_confusable("Lobby") and not c.is_confusable("Cafeteria")
    assert c.is_confusable("unknown place")  # never sure of a name it does not know
    alone = destination_confusability(["601"])
    assert alone.distance["601"] == 1.0 and not alone.is_confusable("601")


@pytest.mark.parametrize(
    ("text", "action"),
    [
        ("where am I?", "where_am_i"),
        ("what is around me", "whats_around"),
        ("what is around", "whats_around"),
        ("what's around", "whats_around"),
        ("how far", "how_far"),
        ("how far is it", "how_far"),
        ("repeat", "repeat"),
        ("say that again", "repeat"),
        ("stop", "stop"),
        ("cancel", "cancel"),
        ("cancel the route", "cancel"),
        ("confirm", "confirm"),
        ("yes", "confirm"),
        ("reset", "reset"),
        ("louder", "louder"),
        ("volume up", "louder"),
        ("quieter", "quieter"),
        ("turn it down", "quieter"),
        ("help", "help"),
        ("what can I say", "help"),
    ],
)
def test_every_fixed_command_parses_with_and_without_the_wake_word(text, action):
    assert parse_intent(text, DEMO) == Intent(action)
    assert parse_intent(f"ISANA, {text}", DEMO) == Intent(action)
    assert parse_intent(f"hey Isana {text} please", DEMO) == Intent(action)


@pytest.mark.parametrize(
    ("text", "name"),
    [
        ("ISANA take me to six oh one", "601"),
        ("navigate to six zero one", "601"),
        ("go to six hundred and one", "601"),
        ("guide me to six hundred one", "601"),
        ("take me to room six twelve", "612"),
        ("take me to six hundred twelve", "612"),
        ("take me to six one two", "612"),
        ("go to six twenty", "620"),
        ("go to one hundred and twelve", "112"),
        ("go to the elevator", "Elevator"),
        ("go to the lift", "Elevator"),
        ("take me to elevator one", "Elevator 1"),
        ("take me to the stairs", "Stairs"),
        ("go to stair one", "Stair 1"),
        ("take me to the lobby", "Lobby"),
        ("take me to the bathroom", "Restroom"),
        ("i want to go to the information desk", "Information desk"),
        ("find the water fountain", "Water fountain"),
    ],
)
def test_spoken_destinations_resolve_to_the_maps_own_name(text, name):
    assert parse_intent(text, DEMO) == Intent("navigate", name)


@pytest.mark.parametrize(
    ("text", "name"),
    [("go to 601", "601"), ("take me to Room 612", "612"), ("go to E15-344", "E15 344"),
     ("Navigate to the Lobby.", "Lobby")],
)
def test_typed_destinations_resolve_like_spoken_ones(text, name):
    assert parse_intent(text, [*DEMO, "E15 344"]) == Intent("navigate", name)


@pytest.mark.parametrize(
    "text",
    ["", "isana", "please", "take me to", "take me to the moon", "go to six oh three",
     "what is the weather like today", "play some music", "stop the music and call mom",
     "where", "navigate"],
)
def test_anything_outside_the_grammar_is_rejected_not_guessed(text):
    assert parse_intent(text, DEMO) is None


def test_an_ambiguous_destination_is_rejected():
    # "lift" names both places when a map has an "Elevator" and a "Lift".
    assert parse_intent("go to the lift", ["Elevator", "Lift"]) == Intent("navigate", "Lift")
    assert parse_intent("go to the elevators", ["Elevator", "Lift"]) is None


def test_room_numbers_have_every_common_spoken_form():
    forms = destination_forms("601")
    for expected in ("six zero one", "six oh one", "six hundred and one", "six hundred one",
                     "room six oh one"):
        assert expected in forms
    forms = destination_forms("612")
    for expected in ("six twelve", "six hundred twelve", "six hundred and twelve", "six one two"):
        assert expected in forms
    assert "e fifteen three forty four" in destination_forms("E15 344")
    assert "the elevator" in destination_forms("Elevator")
    assert "the stairs" in destination_forms("Stairs")


def test_number_forms_cover_four_digit_and_round_numbers():
    assert ("twelve", "oh", "three") in number_forms("1203")
    assert ("fifteen", "hundred") in number_forms("1500")
    assert ("six", "hundred") in number_forms("600")
    assert ("zero", "zero", "seven") in number_forms("007")
    assert ("forty", "two") in number_forms("42")
    with pytest.raises(ValueError, match="not a run of digits"):
        number_forms("6a")


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(100, 999), min_size=1, max_size=12, unique=True), st.data())
def test_every_spoken_form_of_every_room_parses_back_to_that_room(rooms, data):
    names = [str(r) for r in rooms]
    name = data.draw(st.sampled_from(names))
    form = data.draw(st.sampled_from(destination_forms(name)))
    assert parse_intent(f"take me to {form}", names) == Intent("navigate", name)


def test_normalize_text_splits_letters_from_digits_and_drops_punctuation():
    assert normalize_text("Go to E15-344, please!") == ("go", "to", "e", "15", "344", "please")
    assert normalize_text("What\u2019s around?") == ("what's", "around")


def test_phrase_syntax_expands_optionals_and_alternatives():
    from isana.intent import expand

    assert expand(parse_phrase("what is (around | near) [me]")) == [
        ("what", "is", "around"), ("what", "is", "around", "me"),
        ("what", "is", "near"), ("what", "is", "near", "me"),
    ]
    with pytest.raises(ValueError, match="missing"):
        parse_phrase("what is (around")
    with pytest.raises(ValueError, match="unmatched"):
        parse_phrase("what is around]")


def test_intent_is_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        Intent("stop").action = "go"  # type: ignore[misc]


def test_a_grammar_missing_an_action_is_refused_with_the_file_named(tmp_path):
    bad = tmp_path / "commands.toml"
    bad.write_text('[actions]\nstop = ["stop"]\n', encoding="utf-8")
    with pytest.raises(InputFileError, match=r"commands\.toml: \[actions\] must list exactly"):
        load_grammar(bad)


def test_a_grammar_with_a_malformed_phrase_is_refused(tmp_path):
    source = load_grammar().path.read_text(encoding="utf-8")
    text = source.replace('"stop [navigation', '"stop (navigation', 1)
    bad = tmp_path / "commands.toml"
    bad.write_text(text, encoding="utf-8")
    with pytest.raises(InputFileError, match=r"actions\.stop: phrase .* unmatched"):
        load_grammar(bad)


def test_a_grammar_that_is_not_toml_or_absent_is_refused(tmp_path):
    bad = tmp_path / "commands.toml"
    bad.write_text("[actions\n", encoding="utf-8")
    with pytest.raises(InputFileError, match="not valid TOML"):
        load_grammar(bad)
    with pytest.raises(InputFileError, match="command grammar not found"):
        load_grammar(tmp_path / "missing.toml")
