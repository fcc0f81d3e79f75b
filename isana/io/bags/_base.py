"""What every part of a bag source shares: the open reader, the chosen streams, the stats, and
message iteration that turns a read error part-way into a 'truncated' warning."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from importlib.resources import files
from pathlib import Path
from typing import TYPE_CHECKING, Any

from isana.io.sources.base import SourceStats

if TYPE_CHECKING:
    from isana.io.bags.interpolation import _Track
    from isana.io.bags.selection import _DepthChoice, _PoseChoice
    from isana.types import Intrinsics, Pose

_ISANA_DIR = Path(str(files("isana")))


def _raised_outside_isana(err: BaseException) -> bool:
    """Whether the innermost frame of ``err``'s traceback is library code (rosbags, sqlite, ...), not ours."""
    tb = err.__traceback__
    last = None
    while tb is not None:
        last = tb
        tb = tb.tb_next
    if last is None:
        return True
    filename = Path(last.tb_frame.f_code.co_filename).resolve()
    return _ISANA_DIR not in filename.parents


class _BagBase:
    """State and reader helpers of :class:`~isana.io.bags.reader.BagSource`."""

    path: Path
    stats: SourceStats
    _reader: Any
    _topics: dict[str, tuple[str, int]]
    _intrinsics_override: Intrinsics | None
    _depth: _DepthChoice | None
    _pose: _PoseChoice | None
    _camera_infos: list[tuple[int, Intrinsics]]
    _camera_info_topic: str | None
    _track: _Track | None
    _pose_frames_list: Sequence[Pose]
    _use_header: bool

    def _messages(self, conns: list[Any]) -> Iterator[tuple[Any, int, bytes]]:
        """The bag's messages on ``conns``; a read error part-way ends them with a warning (truncated)."""
        it = self._reader.messages(conns)
        while True:
            try:
                item = next(it)
            except StopIteration:
                return
            except Exception as err:
                if not _raised_outside_isana(err):
                    raise
                if not self.stats.truncated:
                    self.stats.truncated = True
                    self.stats.warn(
                        f"{self.path.name}: reading stopped early, the bag is truncated or corrupt "
                        f"({type(err).__name__}: {' '.join(str(err).split())}); frames up to here were used"
                    )
                return
            yield item

    def _connections(self, topic: str) -> list[Any]:
        """The topic's connections of the type chosen for it (a bag may mix types on a topic)."""
        msgtype = self._topics[topic][0] if topic in self._topics else None
        return [c for c in self._reader.connections
                if c.topic == topic and (msgtype is None or c.msgtype == msgtype)]

    def _first_message(self, topic: str) -> tuple[Any, int] | None:
        conns = self._connections(topic)
        for conn, log_ns, raw in self._reader.messages(conns):
            return self._reader.deserialize(raw, conn.msgtype), log_ns
        return None
