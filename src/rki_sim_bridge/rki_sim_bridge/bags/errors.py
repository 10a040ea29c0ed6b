"""Exception hierarchy of the bag tools (``rki_sim_bridge.bags``).

Every error names the file or directory it is about and says what is wrong
and, where it helps, what would be valid, so a node can log it and go on.
"""
from __future__ import annotations

__all__ = ["BagError", "BagNotFoundError", "MetadataMissingError", "BagFormatError", "BagCorruptError",
           "UnknownMessageTypeError", "BagWriteError"]


class BagError(Exception):
    """Base class of all errors raised by ``rki_sim_bridge.bags``.

    Attributes:
        path: File or directory the error is about (as given), or ``""``.
        problem: Human-readable description of what is wrong.
    """

    def __init__(self, path: str, problem: str) -> None:
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}" if self.path else problem)


class BagNotFoundError(BagError, FileNotFoundError):
    """The bag directory (or file) does not exist."""


class MetadataMissingError(BagError, ValueError):
    """A bag directory has no ``metadata.yaml`` (a recording that was not closed, or a copy without it).

    Attributes:
        storage_files: The ``.mcap`` files that were found in the directory.
    """

    def __init__(self, path: str, problem: str, storage_files: list[str]) -> None:
        self.storage_files = list(storage_files)
        super().__init__(path, problem)


class BagFormatError(BagError, ValueError):
    """``metadata.yaml`` or a storage file is not what a rosbag2 MCAP bag must contain."""


class BagCorruptError(BagFormatError):
    """A storage file is truncated or damaged; the messages before the damage were readable.

    Attributes:
        intact_messages: Number of messages of this file read before the damage.
        offset: Byte offset in the file at which reading stopped, or -1 if unknown.
    """

    def __init__(self, path: str, problem: str, intact_messages: int, offset: int = -1) -> None:
        self.intact_messages = intact_messages
        self.offset = offset
        super().__init__(path, problem)


class UnknownMessageTypeError(BagError, LookupError):
    """A message type has no definition: not in the bag, not installed, not in the search path.

    Attributes:
        msgtype: The type, e.g. ``"rki_msgs/msg/LineMap"``.
        searched: Directories that were searched for its ``.msg`` file.
    """

    def __init__(self, path: str, msgtype: str, problem: str, searched: list[str] | None = None) -> None:
        self.msgtype = msgtype
        self.searched = list(searched or [])
        super().__init__(path, problem)


class BagWriteError(BagError, ValueError):
    """A bag cannot be written as asked (the directory exists, a topic is added twice, ...)."""
