"""ISANA console: the indoor navigation engine for blind travellers, and its command line.

The engine is pure (no clock, device or terminal below :mod:`isana.io` and :mod:`isana.hmi`);
``import isana`` imports neither numpy nor Textual.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
