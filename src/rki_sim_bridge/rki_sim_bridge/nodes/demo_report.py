"""What the demo supervisors (mobile_demo, coverage_demo, arm_demo) share: their summary table and JSON file."""
from __future__ import annotations

import json
from pathlib import Path


def summary_table(rows: list[tuple[str, str]]) -> str:
    """The rows as an aligned two-column table, one row per line."""
    width = max(len(k) for k, _ in rows)
    return "\n".join(f"  {k:<{width}}  {v}" for k, v in rows)


def write_summary(path: str, result: dict, indent: int | None = 1) -> None:
    """Write ``result`` as JSON to ``path`` (directories created); an empty path writes nothing."""
    if path:
        file = Path(path)
        file.parent.mkdir(parents=True, exist_ok=True)
        file.write_text(json.dumps(result, indent=indent) + "\n")
