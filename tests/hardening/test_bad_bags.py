"""Bad recordings for ``isana replay``: exit 2 and one line naming the bag and what to do."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.hardening._cli import assert_bad_input, run_cli
from tests.hardening.conftest import JUNK


def _file(name: str, data: bytes) -> object:
    def make(d: Path, good: Path) -> Path:
        p = d / name
        p.write_bytes(data)
        return p
    return make


def _folder(files: dict[str, str]) -> object:
    def make(d: Path, good: Path) -> Path:
        p = d / "ros2_bag"
        p.mkdir()
        for name, text in files.items():
            (p / name).write_text(text.replace("{d}", str(d)), encoding="utf-8")
        return p
    return make


def _cut(fraction: float) -> object:
    def make(d: Path, good: Path) -> Path:
        p = d / "cut.bag"
        data = good.read_bytes()
        p.write_bytes(data[: int(len(data) * fraction)])
        return p
    return make


CASES = {
    "empty .bag": (_file("walk.bag", b""), "is empty"),
    "binary junk .bag": (_file("walk.bag", JUNK), "not a readable bag"),
    "binary junk .mcap": (_file("walk.mcap", JUNK), "not a readable bag"),
    "only a ROS1 magic line": (_file("walk.bag", b"#ROSBAG V2.0\n"), "not a readable bag"),
    "a folder without metadata.yaml": (_folder({}), "not a ROS 2 bag"),
    "metadata.yaml that is junk": (_folder({"metadata.yaml": "::: [ not yaml"}), "not a readable bag"),
    "a ROS1 bag cut off while recording": (_cut(0.5), "rosbag reindex"),
    "a ROS1 bag cut off in its header": (_cut(0.0005), "not a readable bag|rosbag reindex"),
}


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
def test_a_bad_bag_is_refused_in_one_line(case: str, tmp_path: Path,
                                          sim_session: tuple[Path, Path]) -> None:
    make, match = CASES[case]
    bag = make(tmp_path, sim_session[1])  # type: ignore[operator]
    log = tmp_path / "replay.jsonl"
    assert_bad_input(run_cli("replay", bag, "--headless", "--log", log), bag.name, match=match)
    assert not log.exists(), "a refused replay must not leave an empty session log"


def test_yaml_tags_in_a_bag_folder_are_never_executed(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"
    bag = tmp_path / "evil_bag"
    bag.mkdir()
    (bag / "metadata.yaml").write_text(
        f"!!python/object/apply:os.system ['touch {marker}']\n", encoding="utf-8")
    assert_bad_input(run_cli("replay", bag, "--headless", "--log", tmp_path / "r.jsonl"), "evil_bag")
    assert not marker.exists(), "a YAML tag in metadata.yaml ran a command"


@pytest.mark.parametrize(("flags", "match"), [
    (("--pose-frames", "map"), "pose frames .map.: expected PARENT,CHILD"),
    (("--speed", "-1"), "--speed"),
    (("--depth-topic", "/no/such/topic"), "/no/such/topic"),
])
def test_a_bad_replay_flag_is_refused_in_one_line(flags: tuple[str, ...], match: str, tmp_path: Path,
                                                  sim_session: tuple[Path, Path]) -> None:
    log = tmp_path / "r.jsonl"
    assert_bad_input(run_cli("replay", sim_session[1], *flags, "--headless", "--log", log), match=match)
    assert not log.exists(), "a refused replay must not leave an empty session log"
