"""Workspace tests: make the shared helpers in this folder (replay.py) importable."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
