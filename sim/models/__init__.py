"""Project-owned SDF models (written by `python -m sim.models.generate`, loaded as files)."""

from pathlib import Path

__all__ = ["MODELS_DIR"]

MODELS_DIR = Path(__file__).resolve().parent
