"""Bag tools of rki: rosbag2 bags (metadata.yaml v9 + MCAP) written and read without rclpy or rosbag2.

The core of the bag recorder and player nodes; usable from scripts and tests:

* :class:`BagWriter` writes raw CDR messages into a rosbag2 directory, split by size or duration;
* :class:`Bag` reads one back (raw or decoded), salvages damaged files, :func:`reindex` rebuilds metadata;
* :class:`TypeRegistry` supplies message definitions and RIHS01 type hashes, incl. custom types;
* :class:`PlaybackSchedule` maps bag time to wall time for playback at a rate factor.
"""
from .errors import (BagCorruptError, BagError, BagFormatError, BagNotFoundError, BagWriteError,
                     MetadataMissingError, UnknownMessageTypeError)
from .playback import PlaybackSchedule, parse_remappings, select_topics
from .qos import INFINITE_NS, OfferedQos, adapt_playback_qos, qos_list_from_yaml, qos_list_to_yaml
from .reader import Bag, BagInfo, RawMessage, TopicInfo, read_metadata, reindex
from .summary import BagSummary, TopicStats
from .types import TypeRegistry
from .writer import BagWriter, SplitPolicy

__all__ = ["BagCorruptError", "BagError", "BagFormatError", "BagNotFoundError", "BagWriteError",
           "MetadataMissingError", "UnknownMessageTypeError", "PlaybackSchedule", "parse_remappings",
           "select_topics", "INFINITE_NS", "OfferedQos", "adapt_playback_qos", "qos_list_from_yaml",
           "qos_list_to_yaml", "Bag", "BagInfo", "RawMessage", "TopicInfo", "read_metadata", "reindex",
           "BagSummary", "TopicStats", "TypeRegistry", "BagWriter", "SplitPolicy"]
