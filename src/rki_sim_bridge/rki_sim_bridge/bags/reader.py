"""Reading rosbag2 MCAP bags: metadata, raw messages in time order, decoding, salvage, reindex (no rclpy).

:class:`Bag` opens a bag directory (``metadata.yaml`` + ``*.mcap``) or a
single ``.mcap`` file. Messages come as :class:`RawMessage` (topic, type,
receive time [ns], serialized CDR bytes); :meth:`Bag.decode` turns one into a
rosbags message object using the definitions stored in the bag itself.

Damaged input gives a :class:`~rki_sim_bridge.bags.errors.BagError` that
names the file and what is wrong. A truncated or damaged MCAP file is read
sequentially up to the damage: :meth:`Bag.messages` first yields every intact
message and then raises :class:`BagCorruptError` (whose ``intact_messages``
says how many of that file were good); :meth:`Bag.read_intact` returns those
messages together with the errors instead. :func:`reindex` writes a new
``metadata.yaml`` for a directory that lost it (as ``ros2 bag reindex`` does).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Iterator

import yaml
from mcap.reader import make_reader
from mcap.records import Channel, Footer, Message, Schema
from mcap.stream_reader import StreamReader

from .errors import BagCorruptError, BagError, BagFormatError, BagNotFoundError, MetadataMissingError
from .qos import OfferedQos, qos_list_from_yaml
from .summary import BagSummary, TopicStats
from .types import TypeRegistry, registry_from_definitions
from .writer import metadata_dict, write_metadata

__all__ = ["RawMessage", "TopicInfo", "BagInfo", "Bag", "read_metadata", "reindex"]


@dataclass(frozen=True)
class RawMessage:
    """One stored message: topic, type, receive time [ns] and the serialized CDR bytes."""

    topic: str
    msgtype: str
    t_ns: int
    data: bytes


@dataclass(frozen=True)
class TopicInfo:
    """One topic of a bag as listed in its metadata."""

    name: str
    msgtype: str
    serialization_format: str
    offered_qos: tuple[OfferedQos, ...]
    type_hash: str
    message_count: int


@dataclass(frozen=True)
class BagInfo:
    """What ``metadata.yaml`` says about a bag.

    Attributes:
        path: Bag directory (or the .mcap file for a bare file).
        version: rosbag2 metadata version.
        files: Storage files in order.
        topics: Topics by name.
        start_ns: Receive time of the first message [ns].
        duration_ns: Time from the first to the last message [ns].
        message_count: Messages in the bag.
    """

    path: Path
    version: int
    files: tuple[Path, ...]
    topics: dict[str, TopicInfo]
    start_ns: int
    duration_ns: int
    message_count: int


def _mcaps(directory: Path) -> list[Path]:
    """The .mcap files of a directory in split order (``name_2`` before ``name_10``)."""
    def key(p: Path) -> tuple[str, int]:
        stem, _, idx = p.stem.rpartition("_")
        return (stem, int(idx)) if idx.isdigit() else (p.stem, -1)
    return sorted(directory.glob("*.mcap"), key=key)


def read_metadata(path: str | Path) -> BagInfo:
    """Read and check ``metadata.yaml`` of a bag directory.

    Args:
        path: The bag directory or its metadata.yaml.

    Raises:
        BagNotFoundError: The directory does not exist.
        MetadataMissingError: There is no metadata.yaml (the .mcap files found are listed).
        BagFormatError: The file is not valid YAML, not version 4..9, not MCAP storage, or names missing files.
    """
    path = Path(path)
    directory = path.parent if path.name == "metadata.yaml" else path
    meta_path = directory / "metadata.yaml"
    if not directory.exists():
        raise BagNotFoundError(str(directory), "bag directory does not exist")
    if not meta_path.is_file():
        found = [p.name for p in _mcaps(directory)]
        hint = (f"found {', '.join(found)}: the recording was probably not closed cleanly; "
                "rki_sim_bridge.bags.reindex() rebuilds metadata.yaml from them") if found else \
            "and no .mcap file either: this is not a rosbag2 bag"
        raise MetadataMissingError(str(directory), f"no metadata.yaml in the bag directory; {hint}", found)
    src = str(meta_path)
    try:
        data = yaml.safe_load(meta_path.read_text())
    except yaml.YAMLError as exc:
        raise BagFormatError(src, f"not valid YAML: {exc}") from exc
    info = data.get("rosbag2_bagfile_information") if isinstance(data, dict) else None
    if not isinstance(info, dict):
        raise BagFormatError(src, "no mapping 'rosbag2_bagfile_information' at the top level")
    version = info.get("version")
    if not isinstance(version, int) or not 4 <= version <= 9:
        raise BagFormatError(src, f"metadata version {version!r} is not supported; valid: 4..9")
    storage = info.get("storage_identifier")
    if storage != "mcap":
        raise BagFormatError(src, f"storage '{storage}' is not supported; valid: mcap")
    if info.get("compression_mode"):
        raise BagFormatError(src, f"file/message compression '{info.get('compression_mode')}' is not supported; "
                             "only MCAP chunk compression is")
    files = []
    for rel in info.get("relative_file_paths") or []:
        fp = directory / str(rel)
        if not fp.is_file():
            raise BagFormatError(src, f"storage file '{rel}' listed in relative_file_paths does not exist")
        files.append(fp)
    if not files:
        raise BagFormatError(src, "relative_file_paths is empty: the bag has no storage file")
    topics = {}
    for i, entry in enumerate(info.get("topics_with_message_count") or []):
        tm = entry.get("topic_metadata") if isinstance(entry, dict) else None
        if not isinstance(tm, dict) or not tm.get("name") or not tm.get("type"):
            raise BagFormatError(src, f"topics_with_message_count[{i}]: needs topic_metadata with name and type")
        topics[tm["name"]] = TopicInfo(tm["name"], tm["type"], tm.get("serialization_format", "cdr"),
                                       tuple(qos_list_from_yaml(tm.get("offered_qos_profiles"), src)),
                                       str(tm.get("type_description_hash", "")), int(entry.get("message_count", 0)))
    return BagInfo(directory, version, tuple(files), topics,
                   int((info.get("starting_time") or {}).get("nanoseconds_since_epoch", 0)),
                   int((info.get("duration") or {}).get("nanoseconds", 0)), int(info.get("message_count", 0)))


@dataclass
class _FileScan:
    """What one MCAP file holds (from its summary, or from a sequential scan when that is missing)."""

    channels: dict[int, Channel] = field(default_factory=dict)
    schemas: dict[int, Schema] = field(default_factory=dict)
    counts: dict[int, int] = field(default_factory=dict)
    start_ns: int | None = None
    end_ns: int = 0
    error: BagCorruptError | None = None


def _summary(path: Path):
    """The MCAP summary of ``path`` or None when it cannot be read (truncated, no footer, damaged)."""
    try:
        with open(path, "rb") as f:
            summary = make_reader(f).get_summary()
    except Exception:  # the mcap library raises several types for damaged files
        return None
    return summary if summary is not None and summary.statistics is not None and summary.chunk_indexes else None


def _stream(path: Path, channels: dict[int, Channel], schemas: dict[int, Schema]) -> Iterator[Message]:
    """Read ``path`` sequentially, filling channels/schemas, yielding messages; raise at the damage."""
    n = 0
    with open(path, "rb") as f:
        footer = False
        try:
            for rec in StreamReader(f, validate_crcs=True).records:
                if isinstance(rec, Schema):
                    schemas[rec.id] = rec
                elif isinstance(rec, Channel):
                    channels[rec.id] = rec
                elif isinstance(rec, Message):
                    n += 1
                    yield rec
                elif isinstance(rec, Footer):
                    footer = True
        except BagError:
            raise
        except Exception as exc:
            offset = f.tell()
            what = f"{type(exc).__name__}: {exc}" if str(exc) else f"{type(exc).__name__}: unexpected end of file"
            raise BagCorruptError(str(path), f"truncated or damaged near byte {offset} ({what}); {n} messages before it are intact, the rest of the file is lost",
                                  n, offset) from exc
        if not footer:
            raise BagCorruptError(str(path), f"ends without an MCAP footer (truncated, or the recording was not "
                                  f"closed); {n} messages before the end are intact", n, f.tell())


def _scan(path: Path) -> _FileScan:
    scan = _FileScan()
    summary = _summary(path)
    if summary is not None:
        scan.channels, scan.schemas = dict(summary.channels), dict(summary.schemas)
        scan.counts = dict(summary.statistics.channel_message_counts)
        if summary.statistics.message_count:
            scan.start_ns, scan.end_ns = summary.statistics.message_start_time, summary.statistics.message_end_time
        return scan
    try:
        for m in _stream(path, scan.channels, scan.schemas):
            scan.counts[m.channel_id] = scan.counts.get(m.channel_id, 0) + 1
            scan.start_ns = m.log_time if scan.start_ns is None else min(scan.start_ns, m.log_time)
            scan.end_ns = max(scan.end_ns, m.log_time)
    except BagCorruptError as exc:
        scan.error = exc
    return scan


class Bag:
    """A rosbag2 MCAP bag opened for reading.

    Args:
        path: Bag directory with metadata.yaml, or one ``.mcap`` file.

    Raises:
        BagNotFoundError, MetadataMissingError, BagFormatError: See :func:`read_metadata`.
    """

    def __init__(self, path: str | Path) -> None:
        path = Path(path)
        if path.suffix == ".mcap":
            if not path.is_file():
                raise BagNotFoundError(str(path), "MCAP file does not exist")
            self.info = self._info_from_mcap(path)
        else:
            self.info = read_metadata(path)
        self.path = self.info.path
        self._registry: TypeRegistry | None = None
        self._definitions: dict[str, str] | None = None

    @staticmethod
    def _info_from_mcap(path: Path) -> BagInfo:
        scan = _scan(path)
        topics, counts = {}, {}
        for cid, ch in scan.channels.items():
            counts[ch.topic] = counts.get(ch.topic, 0) + scan.counts.get(cid, 0)
        for cid, ch in scan.channels.items():
            schema = scan.schemas.get(ch.schema_id)
            topics[ch.topic] = TopicInfo(ch.topic, schema.name if schema else "", ch.message_encoding,
                                         tuple(qos_list_from_yaml(ch.metadata.get("offered_qos_profiles"), str(path))),
                                         ch.metadata.get("topic_type_hash", ""), counts[ch.topic])
        start = scan.start_ns or 0
        return BagInfo(path, 9, (path,), topics, start, max(0, scan.end_ns - start), sum(counts.values()))

    # ------------------------------------------------------------------ contents
    @property
    def topics(self) -> dict[str, TopicInfo]:
        """Topics by name (from the metadata)."""
        return self.info.topics

    def definitions(self) -> dict[str, str]:
        """``{msgtype: ros2msg definition}`` from the schemas stored in the MCAP files."""
        if self._definitions is None:
            defs: dict[str, str] = {}
            for fp in self.info.files:
                for s in _scan(fp).schemas.values():
                    if s.encoding in ("ros2msg", "") and s.name not in defs:
                        defs[s.name] = s.data.decode()
            self._definitions = defs
        return self._definitions

    def messages(self, topics: Iterable[str] | None = None, start_ns: int | None = None) -> Iterator[RawMessage]:
        """Yield messages in receive-time order (file by file), optionally only some topics / from ``start_ns``.

        Raises:
            BagCorruptError: After the intact messages of a damaged file (the file and offset are named).
        """
        wanted = set(topics) if topics is not None else None
        for fp in self.info.files:
            summary = _summary(fp)
            if summary is not None:
                yield from self._seek_file(fp, wanted, start_ns)
                continue
            channels: dict[int, Channel] = {}
            schemas: dict[int, Schema] = {}
            for m in _stream(fp, channels, schemas):
                ch = channels.get(m.channel_id)
                if ch is None:
                    raise BagCorruptError(str(fp), f"message on channel {m.channel_id} that was never defined", 0)
                if (wanted is None or ch.topic in wanted) and (start_ns is None or m.log_time >= start_ns):
                    sch = schemas.get(ch.schema_id)
                    yield RawMessage(ch.topic, sch.name if sch else "", m.log_time, m.data)

    @staticmethod
    def _seek_file(fp: Path, wanted: set[str] | None, start_ns: int | None) -> Iterator[RawMessage]:
        n = 0
        with open(fp, "rb") as f:
            reader = make_reader(f, validate_crcs=True)
            try:
                for schema, ch, m in reader.iter_messages(topics=list(wanted) if wanted is not None else None,
                                                          starting_at=start_ns, log_time_order=True):
                    n += 1
                    yield RawMessage(ch.topic, schema.name if schema else "", m.log_time, m.data)
            except BagError:
                raise
            except Exception as exc:
                raise BagCorruptError(str(fp), f"damaged chunk ({type(exc).__name__}: {exc}); {n} messages before "
                                      "it were read", n) from exc

    def read_intact(self, topics: Iterable[str] | None = None) -> tuple[list[RawMessage], list[BagError]]:
        """Every message that can be read, and the errors met (one per damaged file, each naming it)."""
        out: list[RawMessage] = []
        errors: list[BagError] = []
        wanted = set(topics) if topics is not None else None
        for fp in self.info.files:
            single = Bag.__new__(Bag)
            single.info = BagInfo(fp, self.info.version, (fp,), self.info.topics, 0, 0, 0)
            try:
                out.extend(single.messages(wanted))
            except BagError as exc:
                errors.append(exc)
        return out, errors

    # ------------------------------------------------------------------ decoding
    def registry(self) -> TypeRegistry:
        """Types defined by the bag's own schemas (for :meth:`decode`)."""
        if self._registry is None:
            self._registry = registry_from_definitions(self.definitions(), str(self.path))
        return self._registry

    def decode(self, msg: RawMessage) -> Any:
        """Deserialize one message with the bag's own definitions.

        Raises:
            UnknownMessageTypeError: The bag has no schema for its type.
            BagFormatError: The bytes do not decode.
        """
        return self.registry().deserialize(msg.data, msg.msgtype, str(self.path))

    def summary(self) -> BagSummary:
        """Counts and rates per topic, computed by reading every message's time."""
        stats: dict[str, TopicStats] = {t: TopicStats() for t in self.topics}
        for m in self.messages():
            stats.setdefault(m.topic, TopicStats()).add(m.t_ns, len(m.data))
        return BagSummary(str(self.path), stats, {t: i.msgtype for t, i in self.topics.items()}, len(self.info.files))


def reindex(path: str | Path) -> Path:
    """Write a new metadata.yaml for a bag directory from its ``.mcap`` files (like ``ros2 bag reindex``).

    Files are scanned sequentially where their summary is lost, so a bag whose
    recorder was killed gets back every message up to the damage.

    Returns:
        Path of the metadata.yaml written.

    Raises:
        BagNotFoundError: The directory does not exist.
        BagFormatError: It holds no .mcap file.
    """
    directory = Path(path)
    if not directory.is_dir():
        raise BagNotFoundError(str(directory), "bag directory does not exist")
    files = _mcaps(directory)
    if not files:
        raise BagFormatError(str(directory), "no .mcap file to reindex")
    rows: dict[str, dict[str, Any]] = {}
    frows = []
    for fp in files:
        scan = _scan(fp)
        total = 0
        for cid, ch in scan.channels.items():
            schema = scan.schemas.get(ch.schema_id)
            row = rows.setdefault(ch.topic, {"name": ch.topic, "type": schema.name if schema else "",
                                             "qos": qos_list_from_yaml(ch.metadata.get("offered_qos_profiles"),
                                                                       str(fp)),
                                             "type_hash": ch.metadata.get("topic_type_hash", ""), "count": 0})
            row["count"] += scan.counts.get(cid, 0)
            total += scan.counts.get(cid, 0)
        frows.append({"path": fp.name, "start_ns": scan.start_ns or 0, "end_ns": scan.end_ns, "count": total})
    return write_metadata(directory, metadata_dict(frows, list(rows.values()),
                                                   custom_data={"reindexed": "true"}))
