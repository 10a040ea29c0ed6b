"""Writing rosbag2 bags (directory + metadata.yaml v9 + MCAP files) from raw CDR, without rclpy.

The layout is the one ``ros2 bag record -s mcap`` writes on Jazzy:

* ``<bag>/metadata.yaml``: ``rosbag2_bagfile_information`` version 9, one
  entry per topic with type, ``cdr``, the offered QoS profiles as a YAML list
  and ``type_description_hash`` (RIHS01), plus per-file start, duration and
  message count;
* ``<bag>/<bag>_<i>.mcap``: MCAP, profile ``ros2``, one ``ros2msg`` schema
  per type, one channel per topic with metadata ``offered_qos_profiles`` (a
  YAML string) and ``topic_type_hash``, and a ``rosbag2`` metadata record.

Messages are stored as the serialized bytes they arrived as (no
re-serialisation). :class:`SplitPolicy` starts a new file when the current
one reaches a size or a time span; every file carries all schemas and
channels, so each stands alone and all of them read as one bag.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, BinaryIO

import yaml
from mcap.writer import CompressionType, Writer as McapWriter

from .errors import BagWriteError, UnknownMessageTypeError
from .qos import OfferedQos, qos_list_to_yaml
from .summary import BagSummary, TopicStats
from .types import TypeRegistry

__all__ = ["SplitPolicy", "BagWriter", "metadata_dict", "write_metadata"]

_RECORD_OVERHEAD = 31  # bytes of an MCAP Message record besides its data (opcode, length, header fields)
_COMPRESSION = {"none": CompressionType.NONE, "zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4}


@dataclass(frozen=True)
class SplitPolicy:
    """When to start a new storage file.

    Attributes:
        max_bytes: Split once the current file holds this many bytes of message records [B]; 0 = never.
        max_duration_ns: Split once the current file spans this much receive time [ns]; 0 = never.
    """

    max_bytes: int = 0
    max_duration_ns: int = 0

    def __post_init__(self) -> None:
        if self.max_bytes < 0 or self.max_duration_ns < 0:
            raise ValueError(f"split limits must be >= 0 (0 = no split), got max_bytes={self.max_bytes}, "
                             f"max_duration_ns={self.max_duration_ns}")

    def should_split(self, file_bytes: int, file_start_ns: int | None, t_ns: int) -> bool:
        """Whether a message at ``t_ns`` [ns] should go to a new file, given the current one's size and start."""
        if file_start_ns is None:
            return False
        if self.max_bytes and file_bytes >= self.max_bytes:
            return True
        return bool(self.max_duration_ns) and t_ns - file_start_ns >= self.max_duration_ns


@dataclass
class _Topic:
    name: str
    msgtype: str
    qos: list[OfferedQos]
    type_hash: str
    definition: str
    stats: TopicStats = field(default_factory=lambda: TopicStats())


@dataclass
class _File:
    path: Path
    stream: BinaryIO
    mcap: McapWriter
    channels: dict[int, int]  # topic id -> channel id in this file
    schemas: dict[str, int]   # type -> schema id in this file
    start_ns: int | None = None
    end_ns: int = 0
    count: int = 0
    bytes: int = 0


def metadata_dict(files: list[dict[str, Any]], topics: list[dict[str, Any]], ros_distro: str = "jazzy",
                  custom_data: dict[str, str] | None = None) -> dict[str, Any]:
    """Build the ``metadata.yaml`` mapping (rosbag2 version 9, MCAP storage).

    Args:
        files: Per file: ``path`` (relative), ``start_ns``, ``end_ns``, ``count``.
        topics: Per topic: ``name``, ``type``, ``qos`` (list of OfferedQos), ``type_hash``, ``count``.
        ros_distro: Distribution named in the metadata.
        custom_data: Free key/value strings stored with the bag.
    """
    used = [f for f in files if f["count"]]
    start = min((f["start_ns"] for f in used), default=0)
    end = max((f["end_ns"] for f in used), default=start)
    return {"rosbag2_bagfile_information": {
        "version": 9,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": int(end - start)},
        "starting_time": {"nanoseconds_since_epoch": int(start)},
        "message_count": int(sum(f["count"] for f in files)),
        "topics_with_message_count": [
            {"topic_metadata": {"name": t["name"], "type": t["type"], "serialization_format": "cdr",
                                "offered_qos_profiles": [q.to_dict() for q in t["qos"]],
                                "type_description_hash": t["type_hash"]},
             "message_count": int(t["count"])} for t in topics],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f["path"] for f in files],
        "files": [{"path": f["path"],
                   "starting_time": {"nanoseconds_since_epoch": int(f["start_ns"] if f["count"] else start)},
                   "duration": {"nanoseconds": int(f["end_ns"] - f["start_ns"]) if f["count"] else 0},
                   "message_count": int(f["count"])} for f in files],
        "custom_data": dict(custom_data or {}),
        "ros_distro": ros_distro,
    }}


def write_metadata(bag_dir: Path, metadata: dict[str, Any]) -> Path:
    """Write ``metadata.yaml`` atomically (temporary file, then rename) and return its path."""
    path = Path(bag_dir) / "metadata.yaml"
    tmp = path.with_suffix(".yaml.tmp")
    tmp.write_text(yaml.safe_dump(metadata, default_flow_style=False, sort_keys=False))
    os.replace(tmp, path)
    return path


class BagWriter:
    """Write a rosbag2 MCAP bag from serialized messages; splits files by size or duration.

    Typical use::

        with BagWriter("run1") as bag:
            tid = bag.add_topic("/scan", "sensor_msgs/msg/LaserScan", [OfferedQos(reliability="best_effort")])
            bag.write(tid, t_ns, cdr_bytes)

    Args:
        path: Bag directory to create; it must not exist.
        split: When to start a new file.
        registry: Source of definitions and hashes (default: Jazzy types + installed .msg files).
        chunk_size: MCAP chunk size [B]; a crash loses at most the open chunk.
        compression: Chunk compression: ``none``, ``zstd`` or ``lz4``.
        ros_distro: Distribution written to the metadata.
        custom_data: Key/value strings stored in metadata.yaml.

    Raises:
        BagWriteError: The directory exists already, or a setting is invalid.
    """

    def __init__(self, path: str | Path, split: SplitPolicy = SplitPolicy(), registry: TypeRegistry | None = None,
                 chunk_size: int = 1 << 20, compression: str = "none", ros_distro: str = "jazzy",
                 custom_data: dict[str, str] | None = None) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise BagWriteError(str(self.path), "bag directory exists already; choose a new output path "
                                "(a bag is never overwritten)")
        if compression not in _COMPRESSION:
            raise BagWriteError(str(self.path), f"compression '{compression}' unknown; valid: {sorted(_COMPRESSION)}")
        if chunk_size < 1024:
            raise BagWriteError(str(self.path), f"chunk_size {chunk_size} B is too small; use >= 1024 B")
        self.split = split
        self.registry = registry or TypeRegistry()
        self.chunk_size = int(chunk_size)
        self.compression = compression
        self.ros_distro = ros_distro
        self.custom_data = dict(custom_data or {})
        self.topics: list[_Topic] = []
        self._by_name: dict[str, int] = {}
        self._done: list[dict[str, Any]] = []
        self._file: _File | None = None
        self.closed = False
        self.path.mkdir(parents=True)
        self._open_file()

    # ------------------------------------------------------------------ files
    def _open_file(self) -> None:
        index = len(self._done)
        fpath = self.path / f"{self.path.name}_{index}.mcap"
        stream = open(fpath, "xb")
        w = McapWriter(stream, chunk_size=self.chunk_size, compression=_COMPRESSION[self.compression])
        w.start(profile="ros2", library="rki_sim_bridge.bags")
        self._file = _File(fpath, stream, w, {}, {})
        for tid in range(len(self.topics)):
            self._register(tid)

    def _register(self, tid: int) -> None:
        f, t = self._file, self.topics[tid]
        assert f is not None
        if t.msgtype not in f.schemas:
            f.schemas[t.msgtype] = f.mcap.register_schema(t.msgtype, "ros2msg", t.definition.encode())
        f.channels[tid] = f.mcap.register_channel(
            t.name, "cdr", f.schemas[t.msgtype],
            {"offered_qos_profiles": qos_list_to_yaml(t.qos), "topic_type_hash": t.type_hash})

    def _close_file(self) -> None:
        f = self._file
        assert f is not None
        info = {"path": f.path.name, "start_ns": f.start_ns or 0, "end_ns": f.end_ns, "count": f.count}
        meta = metadata_dict([*self._done, info], self._topic_rows(), self.ros_distro, self.custom_data)
        f.mcap.add_metadata("rosbag2", {"ROS_DISTRO": self.ros_distro,
                                        "serialized_metadata": yaml.safe_dump(meta["rosbag2_bagfile_information"],
                                                                              sort_keys=False)})
        f.mcap.finish()
        f.stream.close()
        self._done.append(info)
        self._file = None

    def _topic_rows(self) -> list[dict[str, Any]]:
        return [{"name": t.name, "type": t.msgtype, "qos": t.qos, "type_hash": t.type_hash, "count": t.stats.count}
                for t in self.topics]

    # ------------------------------------------------------------------ API
    def add_topic(self, name: str, msgtype: str, offered_qos: list[OfferedQos] | None = None,
                  type_hash: str | None = None) -> int:
        """Add a topic (one connection) and return its id for :meth:`write`.

        Args:
            name: Absolute topic name, e.g. ``/scan``.
            msgtype: ``package/msg/Name``.
            offered_qos: QoS profiles its publishers offered.
            type_hash: RIHS01 hash; default: computed from the definition.

        Raises:
            UnknownMessageTypeError: No definition of ``msgtype`` can be found.
            BagWriteError: The topic was added already, or the bag is closed.
        """
        if self.closed:
            raise BagWriteError(str(self.path), f"cannot add topic '{name}': the bag is closed")
        if name in self._by_name:
            raise BagWriteError(str(self.path), f"topic '{name}' was added already (type {self.topics[self._by_name[name]].msgtype})")
        try:
            definition = self.registry.definition(msgtype)
            computed = self.registry.type_hash(msgtype)
        except UnknownMessageTypeError as exc:
            raise UnknownMessageTypeError(str(self.path), msgtype, f"topic '{name}': {exc.problem}",
                                          exc.searched) from exc
        self.topics.append(_Topic(name, msgtype, list(offered_qos or []), type_hash or computed, definition))
        tid = len(self.topics) - 1
        self._by_name[name] = tid
        self._register(tid)
        return tid

    def topic_id(self, name: str) -> int | None:
        """Id of topic ``name``, or None when it was not added."""
        return self._by_name.get(name)

    def write(self, topic_id: int, t_ns: int, data: bytes | memoryview) -> None:
        """Store one serialized message received at ``t_ns`` [ns] (log and publish time).

        Raises:
            BagWriteError: Unknown topic id or closed bag.
        """
        f = self._file
        if f is None:
            raise BagWriteError(str(self.path), "cannot write: the bag is closed")
        if not 0 <= topic_id < len(self.topics):
            raise BagWriteError(str(self.path), f"unknown topic id {topic_id}; {len(self.topics)} topics were added")
        if self.split.should_split(f.bytes, f.start_ns, t_ns):
            self._close_file()
            self._open_file()
            write_metadata(self.path, metadata_dict(self._done, self._topic_rows(), self.ros_distro,
                                                    self.custom_data))
            f = self._file
        f.mcap.add_message(f.channels[topic_id], log_time=t_ns, data=data, publish_time=t_ns, sequence=0)
        n = len(data) + _RECORD_OVERHEAD
        f.bytes += n
        f.count += 1
        if f.start_ns is None or t_ns < f.start_ns:
            f.start_ns = t_ns
        if t_ns > f.end_ns:
            f.end_ns = t_ns
        self.topics[topic_id].stats.add(t_ns, n)

    def note_lost(self, topic_id: int, count: int) -> None:
        """Count ``count`` messages of a topic that were lost before they reached the writer (for the summary)."""
        self.topics[topic_id].stats.lost += int(count)

    @property
    def files(self) -> list[Path]:
        """Storage files written so far (including the open one)."""
        paths = [self.path / d["path"] for d in self._done]
        return paths + ([self._file.path] if self._file is not None else [])

    def summary(self) -> BagSummary:
        """Counts, rates and losses per topic so far."""
        return BagSummary(str(self.path), {t.name: t.stats for t in self.topics},
                          {t.name: t.msgtype for t in self.topics}, len(self.files))

    def close(self) -> BagSummary:
        """Finish the open file, write metadata.yaml and return the summary; a second call does nothing."""
        if not self.closed:
            self.closed = True
            self._close_file()
            write_metadata(self.path, metadata_dict(self._done, self._topic_rows(), self.ros_distro,
                                                    self.custom_data))
        return self.summary()

    def __enter__(self) -> "BagWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
