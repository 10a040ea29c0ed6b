"""Message definitions and type hashes for writing and decoding bags (rosbags typesys, no rclpy).

:class:`TypeRegistry` starts from rosbags' Jazzy type store (std, geometry,
sensor, nav, ... messages) and adds any other type on first use by reading
its ``.msg`` file from ``<prefix>/share/<package>/msg/<Name>.msg`` of every
prefix on ``AMENT_PREFIX_PATH`` (plus extra directories), together with every
type it refers to. For each type it gives the concatenated ``ros2msg``
definition stored as the MCAP schema and the RIHS01 type hash that live
publishers report as ``topic_type_hash``.
"""
from __future__ import annotations

import os
import re
import sys
from pathlib import Path
from typing import Any, Iterable

from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from .errors import BagFormatError, UnknownMessageTypeError

__all__ = ["TypeRegistry", "msg_search_dirs", "registry_from_definitions", "split_type"]

_PRIMITIVES = {"bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32",
               "int64", "uint64", "string", "wstring", "time", "duration"}
_TYPE_RE = re.compile(r"^([A-Za-z][A-Za-z0-9_]*/)?(msg/)?([A-Za-z][A-Za-z0-9_]*)")


def split_type(msgtype: str) -> tuple[str, str]:
    """Split ``"pkg/msg/Name"`` (or ``"pkg/Name"``) into (package, name).

    Raises:
        ValueError: Not a message type name.
    """
    parts = msgtype.split("/")
    if len(parts) == 3 and parts[1] == "msg" and all(parts):
        return parts[0], parts[2]
    if len(parts) == 2 and all(parts):
        return parts[0], parts[1]
    raise ValueError(f"'{msgtype}' is not a message type name (expected package/msg/Name)")


def msg_search_dirs(extra: Iterable[str | Path] = ()) -> list[Path]:
    """Directories holding ``<package>/msg/*.msg``: extra dirs, then ``share`` of each AMENT_PREFIX_PATH entry."""
    dirs = [Path(d) for d in extra]
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p] or [sys.prefix]
    dirs += [Path(p) / "share" for p in prefixes]
    return dirs


def _referenced_types(text: str, package: str) -> set[str]:
    """Non-primitive field types named in a .msg text, as ``pkg/msg/Name``."""
    out = set()
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        token = line.split()[0]
        token = re.sub(r"\[.*\]$", "", token)
        token = token.split("<=")[0]
        if token in _PRIMITIVES:
            continue
        m = _TYPE_RE.match(token)
        if not m:
            continue
        pkg = (m.group(1) or f"{package}/").rstrip("/")
        if token == "Header" and not m.group(1):
            pkg = "std_msgs"
        out.add(f"{pkg}/msg/{m.group(3)}")
    return out


class TypeRegistry:
    """Message types known for writing and decoding: rosbags' Jazzy store plus .msg files found on demand.

    Args:
        extra_dirs: Directories searched first, each holding ``<package>/msg/<Name>.msg``.
        empty: Start from an empty store (decoding from a bag's own definitions) instead of Jazzy's.
    """

    def __init__(self, extra_dirs: Iterable[str | Path] = (), empty: bool = False) -> None:
        self.store = get_typestore(Stores.EMPTY if empty else Stores.ROS2_JAZZY)
        self.search_dirs = msg_search_dirs(extra_dirs) if not empty else [Path(d) for d in extra_dirs]

    def known(self, msgtype: str) -> bool:
        """Whether ``msgtype`` is registered already."""
        return msgtype in self.store.fielddefs

    def ensure(self, msgtype: str) -> None:
        """Register ``msgtype`` and everything it refers to, reading .msg files where needed.

        Raises:
            UnknownMessageTypeError: No definition found; the message lists the directories searched.
        """
        if self.known(msgtype):
            return
        pending, found = [msgtype], {}
        while pending:
            t = pending.pop()
            if t in found or self.known(t):
                continue
            try:
                pkg, name = split_type(t)
            except ValueError as exc:
                raise UnknownMessageTypeError("", t, str(exc)) from exc
            path = next((d / pkg / "msg" / f"{name}.msg" for d in self.search_dirs
                         if (d / pkg / "msg" / f"{name}.msg").is_file()), None)
            if path is None:
                where = ", ".join(str(d) for d in self.search_dirs) or "(no directories)"
                needed = "" if t == msgtype else f" (needed by {msgtype})"
                raise UnknownMessageTypeError(
                    "", t, f"message type '{t}'{needed} is unknown: no {pkg}/msg/{name}.msg in {where}; "
                    f"install its interface package or add its share directory to AMENT_PREFIX_PATH",
                    [str(d) for d in self.search_dirs])
            text = path.read_text()
            found[t] = (text, path)
            pending.extend(_referenced_types(text, pkg) - set(found))
        for t, (text, path) in found.items():
            try:
                self.store.register(get_types_from_msg(text, t))
            except Exception as exc:  # rosbags raises its own parse errors
                raise BagFormatError(str(path), f"cannot parse definition of '{t}': {exc}") from exc

    def definition(self, msgtype: str) -> str:
        """The concatenated ros2msg definition of ``msgtype`` (the MCAP schema text)."""
        self.ensure(msgtype)
        text, _ = self.store.generate_msgdef(msgtype, ros_version=2)
        return text

    def type_hash(self, msgtype: str) -> str:
        """The RIHS01 hash of ``msgtype``, e.g. ``"RIHS01_8cd1..."`` (equals a live topic_type_hash)."""
        self.ensure(msgtype)
        return self.store.hash_rihs01(msgtype)

    def register_definition(self, msgtype: str, text: str, source: str = "") -> None:
        """Register ``msgtype`` from a concatenated ros2msg definition (an MCAP schema).

        Raises:
            BagFormatError: The text is not a valid definition (``source`` names the file).
        """
        if self.known(msgtype):
            return
        try:
            self.store.register(get_types_from_msg(text, msgtype))
        except Exception as exc:
            raise BagFormatError(source, f"schema of '{msgtype}' cannot be parsed: {exc}") from exc

    def deserialize(self, data: bytes | memoryview, msgtype: str, source: str = "") -> Any:
        """Decode CDR ``data`` of ``msgtype`` into a rosbags message object (dataclass-like).

        Raises:
            UnknownMessageTypeError: No definition of ``msgtype`` is registered.
            BagFormatError: The bytes do not decode as ``msgtype``.
        """
        if not self.known(msgtype):
            raise UnknownMessageTypeError(source, msgtype, f"no definition of message type '{msgtype}' "
                                          "(the bag has no schema for it and it is not registered)")
        try:
            return self.store.deserialize_cdr(data, msgtype)
        except Exception as exc:
            raise BagFormatError(source, f"a '{msgtype}' message does not decode: {exc}") from exc


def registry_from_definitions(definitions: dict[str, str], source: str = "") -> TypeRegistry:
    """A registry holding exactly the given ``{msgtype: ros2msg definition}`` (e.g. a bag's schemas)."""
    reg = TypeRegistry(empty=True)
    for t, text in definitions.items():
        reg.register_definition(t, text, source)
    return reg
