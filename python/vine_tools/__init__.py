"""Vine's data in Python: logs as typed messages and pandas tables (log.py), MCAP export
(mcap_export.py), a live Foxglove bridge (bridge.py), and the figures (figures.py)."""
from .log import Event, Log, decode_image
from .types import load_vine_lcm, message_types

__all__ = ["Event", "Log", "decode_image", "load_vine_lcm", "message_types"]
