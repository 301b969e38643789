"""Project-owned SDF models (written by `python -m sim.models.generate`, loaded as files)."""

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent
