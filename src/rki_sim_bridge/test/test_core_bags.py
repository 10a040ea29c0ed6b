"""Unit tests of rki_sim_bridge.bags (no rclpy): writing, reading, metadata, splitting, damage, timing."""
from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from rki_sim_bridge.bags import (Bag, BagCorruptError, BagNotFoundError, BagWriteError, BagWriter,
                                 MetadataMissingError, OfferedQos, PlaybackSchedule, SplitPolicy, TypeRegistry,
                                 UnknownMessageTypeError, adapt_playback_qos, parse_remappings, qos_list_from_yaml,
                                 qos_list_to_yaml, reindex, select_topics)

BAGS_DIR = Path(__file__).resolve().parents[1] / "rki_sim_bridge" / "bags"
SENSOR = OfferedQos(history="unknown", depth=0, reliability="best_effort", durability="volatile")
LATCHED = OfferedQos(history="unknown", depth=0, reliability="reliable", durability="transient_local")


@pytest.fixture(scope="module")
def reg() -> TypeRegistry:
    r = TypeRegistry()
    r.ensure("rki_msgs/msg/LineMap")
    return r


def int64(reg: TypeRegistry, value: int) -> bytes:
    return reg.store.serialize_cdr(reg.store.types["std_msgs/msg/Int64"](data=value), "std_msgs/msg/Int64")


def line_map(reg: TypeRegistry, n: int) -> bytes:
    """A rki_msgs/LineMap with n segments, segment i from (i, 0) to (i + 1, 2) [m]."""
    T = reg.store.types
    P, S = T["geometry_msgs/msg/Point"], T["rki_msgs/msg/LineSegment"]
    segs = [S(id=i + 1, start=P(x=float(i), y=0.0, z=0.0), end=P(x=i + 1.0, y=2.0, z=0.0), a=1.0, b=0.0, c=float(i),
              fit_error=0.01, num_points=10 + i, observations=1) for i in range(n)]
    header = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=3, nanosec=5), frame_id="map")
    msg = T["rki_msgs/msg/LineMap"](header=header, floor=2, lines=segs, scans_integrated=7)
    return reg.store.serialize_cdr(msg, "rki_msgs/msg/LineMap")


def write_numbers(path: Path, reg: TypeRegistry, n: int = 100, step_ns: int = 1_000_000, **kw) -> BagWriter:
    """A bag of n std_msgs/Int64 0..n-1 on /numbers, one every step_ns [ns] from t = 1 s."""
    w = BagWriter(path, registry=reg, **kw)
    tid = w.add_topic("/numbers", "std_msgs/msg/Int64", [SENSOR])
    for i in range(n):
        w.write(tid, 1_000_000_000 + i * step_ns, int64(reg, i))
    w.close()
    return w


def write_mixed(path: Path, reg: TypeRegistry) -> None:
    """10 Int64 on /numbers and 2 LineMaps (3 and 5 segments) on /line_map."""
    with BagWriter(path, registry=reg) as w:
        a = w.add_topic("/numbers", "std_msgs/msg/Int64", [SENSOR])
        b = w.add_topic("/line_map", "rki_msgs/msg/LineMap", [LATCHED])
        for i in range(10):
            w.write(a, 100 + i * 10, int64(reg, i))
        w.write(b, 105, line_map(reg, 3))
        w.write(b, 195, line_map(reg, 5))


# ---------------------------------------------------------------------- round trips
def test_rosbags_anyreader_reads_std_and_rki_messages_back(tmp_path, reg):
    """AnyReader (definitions from the bag) decodes the Int64 values and the LineMap segments written."""
    write_mixed(tmp_path / "b", reg)
    with AnyReader([tmp_path / "b"]) as r:
        got = [(c.topic, t, r.deserialize(raw, c.msgtype)) for c, t, raw in r.messages()]
    numbers = [m.data for topic, _, m in got if topic == "/numbers"]
    maps = [m for topic, _, m in got if topic == "/line_map"]
    assert numbers == list(range(10))
    assert [len(m.lines) for m in maps] == [3, 5] and maps[1].lines[4].end.x == 5.0 and maps[0].header.frame_id == "map"
    assert [t for _, t, _ in got] == sorted(t for _, t, _ in got)


def test_mcap_ros2_decoder_reads_std_and_rki_messages_back(tmp_path, reg):
    """The mcap library with mcap_ros2's decoder decodes the same content from the .mcap file."""
    write_mixed(tmp_path / "b", reg)
    with open(tmp_path / "b" / "b_0.mcap", "rb") as f:
        got = [(ch.topic, m.log_time, d) for _, ch, m, d in
               make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages()]
    assert [d.data for topic, _, d in got if topic == "/numbers"] == list(range(10))
    maps = [d for topic, _, d in got if topic == "/line_map"]
    assert maps[0].lines[2].start.x == 2.0 and maps[1].scans_integrated == 7


def test_stored_bytes_are_the_written_bytes(tmp_path, reg):
    """The reader returns the CDR bytes exactly as written (no re-serialisation) with their times."""
    write_numbers(tmp_path / "b", reg, n=5)
    msgs = list(Bag(tmp_path / "b").messages())
    assert [m.data for m in msgs] == [int64(reg, i) for i in range(5)]
    assert [m.t_ns for m in msgs] == [1_000_000_000 + i * 1_000_000 for i in range(5)]


def test_bag_decode_uses_the_bags_own_definitions(tmp_path, reg):
    """Bag.decode turns a stored LineMap back into its fields."""
    write_mixed(tmp_path / "b", reg)
    bag = Bag(tmp_path / "b")
    m = bag.decode(next(bag.messages(["/line_map"])))
    assert m.floor == 2 and [s.num_points for s in m.lines] == [10, 11, 12]


# ---------------------------------------------------------------------- metadata
def test_metadata_v9_lists_qos_and_the_reference_type_hash(tmp_path, reg):
    """metadata.yaml is version 9 with QoS as a YAML list and the RIHS01 hash rosidl generated for LineMap."""
    write_mixed(tmp_path / "b", reg)
    info = yaml.safe_load((tmp_path / "b" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["version"] == 9 and info["storage_identifier"] == "mcap" and info["message_count"] == 12
    topics = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    lm = topics["/line_map"]["topic_metadata"]
    assert isinstance(lm["offered_qos_profiles"], list)
    assert lm["offered_qos_profiles"][0]["durability"] == "transient_local"
    reference = json.loads(next(p for p in (Path(d) / "rki_msgs" / "msg" / "LineMap.json" for d in reg.search_dirs)
                                if p.is_file()).read_text())
    assert lm["type_description_hash"] in json.dumps(reference)
    assert topics["/numbers"]["message_count"] == 10 and info["relative_file_paths"] == ["b_0.mcap"]


def test_mcap_channels_carry_qos_as_yaml_string_and_type_hash(tmp_path, reg):
    """Each MCAP channel has offered_qos_profiles (a YAML string) and topic_type_hash in its metadata."""
    write_mixed(tmp_path / "b", reg)
    with open(tmp_path / "b" / "b_0.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    ch = next(c for c in summary.channels.values() if c.topic == "/numbers")
    assert isinstance(ch.metadata["offered_qos_profiles"], str)
    assert qos_list_from_yaml(ch.metadata["offered_qos_profiles"]) == [SENSOR]
    assert ch.metadata["topic_type_hash"] == reg.type_hash("std_msgs/msg/Int64")
    assert summary.schemas[ch.schema_id].encoding == "ros2msg"


def test_qos_profiles_survive_yaml_and_v8_integer_enums_parse():
    """A profile list round-trips through YAML; rosbag2 v8 integer enums map to the same names."""
    profiles = [SENSOR, OfferedQos(history="keep_last", depth=5, deadline_ns=1_500_000_000)]
    assert qos_list_from_yaml(qos_list_to_yaml(profiles)) == profiles
    v8 = qos_list_from_yaml("- history: 3\n  depth: 0\n  reliability: 2\n  durability: 1\n  liveliness: 1\n")
    assert (v8[0].history, v8[0].reliability, v8[0].durability) == ("unknown", "best_effort", "transient_local")


# ---------------------------------------------------------------------- split
def test_split_by_size_gives_several_files_read_as_one_bag(tmp_path, reg):
    """A 4 kB size limit gives several files that both readers read as one bag of every message in order."""
    w = write_numbers(tmp_path / "b", reg, n=500, split=SplitPolicy(max_bytes=4000), chunk_size=1024)
    assert len(w.files) >= 3
    info = yaml.safe_load((tmp_path / "b" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert info["relative_file_paths"] == [p.name for p in w.files]
    assert sum(f["message_count"] for f in info["files"]) == 500
    assert [int.from_bytes(m.data[4:12], "little") for m in Bag(tmp_path / "b").messages()] == list(range(500))
    with AnyReader([tmp_path / "b"]) as r:
        assert [r.deserialize(raw, c.msgtype).data for c, _, raw in r.messages()] == list(range(500))


def test_split_by_duration_starts_a_file_per_interval(tmp_path, reg):
    """100 messages over 0.99 s with a 0.25 s limit give 4 files of 25 messages."""
    w = write_numbers(tmp_path / "b", reg, n=100, step_ns=10_000_000, split=SplitPolicy(max_duration_ns=250_000_000))
    info = yaml.safe_load((tmp_path / "b" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert len(w.files) == 4 and [f["message_count"] for f in info["files"]] == [25, 25, 25, 25]


# ---------------------------------------------------------------------- bad input
def test_truncated_file_yields_intact_messages_then_a_clear_error(tmp_path, reg):
    """Cut in half, the file gives its first messages in order, then an error naming it and the count."""
    w = write_numbers(tmp_path / "b", reg, n=1000, chunk_size=1024)
    data = w.files[0].read_bytes()
    w.files[0].write_bytes(data[: len(data) // 2])
    got = []
    with pytest.raises(BagCorruptError) as err:
        for m in Bag(tmp_path / "b").messages():
            got.append(m)
    assert "b_0.mcap" in str(err.value) and "truncated" in str(err.value)
    assert 300 < len(got) < 1000 and err.value.intact_messages == len(got)
    assert [int.from_bytes(m.data[4:12], "little") for m in got] == list(range(len(got)))


def test_damaged_chunk_is_reported_and_earlier_messages_kept(tmp_path, reg):
    """Overwritten bytes in the middle fail the chunk CRC; read_intact returns the messages before it."""
    w = write_numbers(tmp_path / "b", reg, n=1000, chunk_size=1024)
    data = bytearray(w.files[0].read_bytes())
    mid = len(data) // 2
    data[mid:mid + 64] = b"\xa5" * 64
    w.files[0].write_bytes(bytes(data))
    msgs, errors = Bag(tmp_path / "b").read_intact()
    assert len(errors) == 1 and "b_0.mcap" in str(errors[0])
    assert 200 < len(msgs) < 1000
    assert [int.from_bytes(m.data[4:12], "little") for m in msgs] == list(range(len(msgs)))


def test_missing_metadata_names_directory_and_reindex_restores_it(tmp_path, reg):
    """Without metadata.yaml the error names the directory and the .mcap found; reindex makes it readable."""
    write_numbers(tmp_path / "b", reg, n=20)
    (tmp_path / "b" / "metadata.yaml").unlink()
    with pytest.raises(MetadataMissingError) as err:
        Bag(tmp_path / "b")
    assert str(tmp_path / "b") in str(err.value) and "b_0.mcap" in str(err.value)
    reindex(tmp_path / "b")
    bag = Bag(tmp_path / "b")
    assert bag.info.message_count == 20 and bag.topics["/numbers"].offered_qos == (SENSOR,)


def test_missing_bag_and_bad_metadata_are_named(tmp_path):
    """A missing directory and a metadata.yaml of another storage each give an error naming the path."""
    with pytest.raises(BagNotFoundError, match="does not exist"):
        Bag(tmp_path / "nope")
    (tmp_path / "s").mkdir()
    (tmp_path / "s" / "metadata.yaml").write_text(
        "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: sqlite3\n")
    with pytest.raises(Exception, match=r"metadata.yaml: storage 'sqlite3' is not supported; valid: mcap"):
        Bag(tmp_path / "s")


def test_unknown_type_error_names_type_and_search_path(tmp_path, reg):
    """Adding a topic of a type without definition names the type, the topic and where it was searched."""
    w = BagWriter(tmp_path / "b", registry=reg)
    with pytest.raises(UnknownMessageTypeError) as err:
        w.add_topic("/x", "nonexistent_msgs/msg/Thing")
    assert "nonexistent_msgs/msg/Thing" in str(err.value) and "'/x'" in str(err.value)
    assert err.value.searched and str(reg.search_dirs[-1]) in str(err.value)
    w.close()


def test_existing_bag_directory_is_never_overwritten(tmp_path, reg):
    """Writing into an existing directory is refused with its name."""
    (tmp_path / "b").mkdir()
    with pytest.raises(BagWriteError, match="exists already"):
        BagWriter(tmp_path / "b", registry=reg)


def test_bare_mcap_file_opens_without_metadata(tmp_path, reg):
    """A single .mcap file is a bag too: topics and QoS come from its channels."""
    write_mixed(tmp_path / "b", reg)
    bag = Bag(tmp_path / "b" / "b_0.mcap")
    assert bag.topics["/line_map"].offered_qos == (LATCHED,) and len(list(bag.messages())) == 12


# ---------------------------------------------------------------------- playback helpers
def test_schedule_maps_bag_time_to_wall_time_at_a_rate():
    """At rate 2, a message 1 s into the bag is due 0.5 s after start; the clock maps back."""
    s = PlaybackSchedule(t_start_ns=10_000_000_000, wall_start_ns=5_000, rate=2.0)
    assert s.wall_due_ns(11_000_000_000) == 5_000 + 500_000_000
    assert s.bag_time_ns(5_000 + 500_000_000) == 11_000_000_000
    assert PlaybackSchedule(0, 7, rate=0.0).wall_due_ns(10 ** 12) == 7


def test_playback_qos_keeps_agreeing_profiles_and_falls_back_on_mixed():
    """Agreeing publishers keep their QoS; mixed ones give reliable/volatile with a warning."""
    q, warning = adapt_playback_qos([LATCHED, LATCHED])
    assert (q.reliability, q.durability, q.depth, warning) == ("reliable", "transient_local", 10, "")
    q, warning = adapt_playback_qos([LATCHED, SENSOR])
    assert (q.reliability, q.durability) == ("reliable", "volatile") and "different QoS" in warning


def test_remappings_and_topic_selection_validate_names():
    """Remappings parse to absolute names; a bad entry and an unknown topic give errors naming them."""
    assert parse_remappings(["scan:=/scan_replay", ""]) == {"/scan": "/scan_replay"}
    with pytest.raises(ValueError, match="'scan=x'"):
        parse_remappings(["scan=x"])
    assert select_topics(["/a", "/b"], [""]) == ["/a", "/b"]
    with pytest.raises(ValueError, match=r"\['/c'\] not in the bag; it has \['/a', '/b'\]"):
        select_topics(["/a", "/b"], ["c"])


def test_core_modules_import_no_rclpy_and_no_message_packages():
    """The bags package (the core) imports neither rclpy nor any *_msgs package."""
    for path in BAGS_DIR.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            for n in names:
                assert not n.startswith("rclpy") and not n.split(".")[0].endswith("_msgs"), f"{path.name}: {n}"
