"""Opening a ROS bag with ``rosbags`` (imported lazily: the ``ros`` extra) and reading its messages.

A bag is a ROS 2 folder (``metadata.yaml`` and ``.db3`` or ``.mcap`` files), a bare ``.db3`` or
``.mcap`` file, or a ROS 1 ``.bag`` file. Every failure of the library (a truncated file, a broken
index, a message that does not deserialize) becomes a ``SceneError`` naming the bag, so the CLI says
``error:``/``fix:`` and exits 2.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from finder.errors import ConfigError, SceneError

INSTALL = "pip install 'finder-grounding[ros]' (the ros extra: the pure-Python rosbags library)"
CORRUPT_FIX = (
    "copy the bag again; a ROS 2 bag cut short by a crash can be repaired with `ros2 bag reindex BAG`, "
    "a ROS 1 bag with `rosbag reindex BAG.bag`"
)


def require_rosbags() -> Any:
    """The ``rosbags.highlevel`` module, or a ConfigError naming the extra to install."""
    try:
        from rosbags import highlevel
    except ImportError as e:
        raise ConfigError(f"reading ROS bags needs the rosbags library ({e})", INSTALL) from None
    return highlevel


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag: its name, message type (``sensor_msgs/msg/Image``) and message count."""

    name: str
    msgtype: str
    count: int

    @property
    def kind(self) -> str:
        """The type's short name (``Image``), the same for ROS 1 and ROS 2 spellings."""
        return self.msgtype.rsplit("/", 1)[-1]


def bag_kind(path: Path) -> str:
    """``rosbag1``, ``rosbag2 (sqlite3)`` or ``rosbag2 (mcap)`` from the path alone."""
    if path.suffix == ".bag":
        return "rosbag1"
    if path.suffix in (".db3", ".mcap"):
        return f"rosbag2 ({'sqlite3' if path.suffix == '.db3' else 'mcap'})"
    return "rosbag2 (mcap)" if any(path.glob("*.mcap")) else "rosbag2 (sqlite3)"


class Bag:
    """An open bag: ``topics`` (name -> TopicInfo) and ``messages(topics)`` yielding
    ``(topic, log time ns, message)`` in log-time order, deserialized."""

    def __init__(self, path: Path, reader: Any):
        self.path = path
        self.reader = reader
        self.kind = bag_kind(path)
        self.topics: dict[str, TopicInfo] = {
            name: TopicInfo(name, info.msgtype or "?", int(info.msgcount)) for name, info in reader.topics.items()
        }

    def messages(self, topics: list[str]) -> Iterator[tuple[str, int, Any]]:
        conns = [c for c in self.reader.connections if c.topic in set(topics)]
        if not conns:
            return
        it = self.reader.messages(connections=conns)
        while True:
            try:
                conn, t_ns, raw = next(it)
                msg = self.reader.deserialize(raw, conn.msgtype)
            except StopIteration:
                return
            except Exception as e:  # the library's many kinds: truncated chunk, bad CDR, sqlite error
                raise corrupt(self.path, e) from None
            yield conn.topic, int(t_ns), msg


def corrupt(path: Path, e: BaseException) -> SceneError:
    why = f"{type(e).__name__}: {e}".strip()
    return SceneError(f"cannot read bag {path}: it is truncated or corrupt ({why[:200]})", CORRUPT_FIX)


@contextmanager
def open_bag(path: Path | str) -> Iterator[Bag]:
    """An open ``Bag`` (SceneError when the path is no bag or the bag cannot be read)."""
    highlevel = require_rosbags()
    path = Path(path)
    if not path.exists():
        raise SceneError(f"bag {path} does not exist", "pass a ROS 2 bag folder, a .db3/.mcap file or a ROS 1 .bag")
    from finder.ingest import is_bag

    if not is_bag(path):
        raise SceneError(
            f"{path} is not a ROS bag",
            "pass a ROS 2 bag folder (metadata.yaml + .db3/.mcap), a .db3 or .mcap file, or a ROS 1 .bag file",
        )
    try:
        reader = highlevel.AnyReader([path])
        reader.open()
    except Exception as e:  # missing metadata key, bad header, truncated index ...
        raise corrupt(path, e) from None
    try:
        yield Bag(path, reader)
    finally:
        try:
            reader.close()
        except Exception:  # closing a reader that failed mid-read: nothing more to report
            pass


def list_topics(path: Path | str) -> tuple[str, list[TopicInfo]]:
    """The bag's kind and its topics, sorted by name (``finder ingest BAG --list``)."""
    with open_bag(path) as bag:
        return bag.kind, sorted(bag.topics.values(), key=lambda t: t.name)


def stamp_ns(msg: Any) -> int:
    """A message's header stamp in nanoseconds (ROS 1 and ROS 2 both read as sec/nanosec)."""
    s = msg.header.stamp
    return int(s.sec) * 1_000_000_000 + int(s.nanosec)


def frame_of(msg: Any) -> str:
    """A message's header frame_id without a leading '/' (ROS 1 often writes ``/map``)."""
    return str(msg.header.frame_id).lstrip("/")
