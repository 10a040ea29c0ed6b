"""Known landmark positions for localization (lecture 2.1, "Positionsbestimmung").

A landmark map is read from any YAML file with a ``landmarks`` list of
``{id, floor, x, y}`` entries [m, map frame of the floor] — the world files of
the simulator have this list, and so can a map surveyed on a real site.
"""
from __future__ import annotations

import math
from pathlib import Path

import yaml

from rki_mobile.core.errors import InvalidInput


def load_landmark_map(path: str | Path) -> dict[int, dict[int, tuple[float, float]]]:
    """Return ``{floor: {id: (x, y)}}`` from the ``landmarks`` list of a YAML file.

    Raises:
        InvalidInput: Missing file, invalid YAML, a missing list, or an entry with a
            missing/non-finite value or a duplicate id on its floor (named, e.g.
            ``world.yaml: landmarks[3]: missing key 'x'``).
    """
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise InvalidInput(f"landmark file '{path}' cannot be read: {exc}") from exc
    except yaml.YAMLError as exc:
        raise InvalidInput(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(data, dict) or not isinstance(data.get("landmarks"), list):
        raise InvalidInput(f"{path}: expected a mapping with a list 'landmarks' of {{id, floor, x, y}}")
    out: dict[int, dict[int, tuple[float, float]]] = {}
    for i, entry in enumerate(data["landmarks"]):
        where = f"{path}: landmarks[{i}]"
        if not isinstance(entry, dict):
            raise InvalidInput(f"{where}: expected a mapping {{id, floor, x, y}}")
        for key in ("id", "x", "y"):
            if key not in entry:
                raise InvalidInput(f"{where}: missing key '{key}'")
        try:
            lid, floor = int(entry["id"]), int(entry.get("floor", 0))
            x, y = float(entry["x"]), float(entry["y"])
        except (TypeError, ValueError) as exc:
            raise InvalidInput(f"{where}: malformed value: {exc}") from exc
        if not (math.isfinite(x) and math.isfinite(y)):
            raise InvalidInput(f"{where}: position ({x}, {y}) is not finite")
        if lid in out.setdefault(floor, {}):
            raise InvalidInput(f"{where}: duplicate landmark id {lid} on floor {floor}")
        out[floor][lid] = (x, y)
    return out
