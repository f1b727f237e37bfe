"""A Vine LCM log as typed messages and as one pandas table per channel.

    from vine_tools import Log
    log = Log("data/logs/fig19_grow_to_light.lcmlog")
    log.channels()                         # {"VINE_SERVO_STATUS": 1423, ...}
    status = log.table("VINE_SERVO_STATUS")   # one row per message, a column per field
    for event in log.messages("VINE_FEATURE"):
        event.message.pixel_uv              # vine_lcm.image_feature_t

LCM's own reader (lcm.EventLog) underneath. A message whose type is not a Vine type or that
fails to decode is skipped and counted (Log.dropped), never raised; a truncated log ends at
its last whole event (Log.defect says so).
"""
import collections
import dataclasses

import lcm
import numpy as np
import pandas as pd

from .types import flatten, message_types


class EventReader:
    """lcm.EventLog's events in order; afterwards `defect` says why reading stopped early (a
    truncated or corrupt tail: LCM's reader just stops there, so the position is checked)."""

    def __init__(self, path):
        self.path = str(path)
        self.defect = None
        self.events = 0

    def __iter__(self):
        try:
            log = lcm.EventLog(self.path, "r")
        except (IOError, OSError) as error:
            raise ValueError(f"{self.path}: cannot open: {error}")
        try:
            while True:
                position = log.tell()
                try:
                    e = log.read_next_event()
                except (IOError, OSError, ValueError) as error:
                    self.defect = f"{self.path}: corrupt after {self.events} events (byte {position}): {error}"
                    return
                if e is None:
                    if position < log.size():
                        self.defect = (f"{self.path}: truncated after {self.events} events "
                                       f"(byte {position} of {log.size()})")
                    return
                self.events += 1
                yield e
        finally:
            log.close()


@dataclasses.dataclass
class Event:
    channel: str
    log_utime: int      # when the logger received it [us]
    message: object     # a vine_lcm type
    data: bytes         # the encoded message, as on the bus


class Log:
    def __init__(self, path):
        self.path = str(path)
        self._types = message_types()
        self._events = None
        self.dropped = collections.Counter()   # channel -> messages skipped
        self.defect = None                     # why reading stopped early, if it did

    def _read(self):
        if self._events is not None:
            return self._events
        events = []
        reader = EventReader(self.path)
        for e in reader:
            cls = self._types.get(e.data[:8])
            try:
                message = cls.decode(e.data) if cls else None
            except Exception:   # lcm-gen's decoders raise ValueError or struct.error
                message = None
            if message is None:
                self.dropped[e.channel] += 1
                continue
            events.append(Event(e.channel, e.timestamp, message, e.data))
        self.defect = reader.defect
        self._events = events
        return events

    def events(self):
        """Every decoded event, in log order."""
        return list(self._read())

    def messages(self, channel):
        return [e for e in self._read() if e.channel == channel]

    def channels(self):
        """{channel: decoded message count}, in order of first appearance."""
        counts = collections.Counter()
        for e in self._read():
            counts[e.channel] += 1
        return dict(counts)

    def start_utime(self):
        """The first event's log time [us]: t_s = 0 in every table."""
        events = self._read()
        return events[0].log_utime if events else 0

    def table(self, channel):
        """One row per message on `channel`: log_utime, t_s (seconds since the log's first
        event) and every field (arrays flattened: "spam_pressure_kpa[0]" ...)."""
        t0 = self.start_utime()
        rows = []
        for e in self.messages(channel):
            row = {"log_utime": e.log_utime, "t_s": (e.log_utime - t0) * 1e-6}
            rows.append(flatten(e.message, out=row))
        if not rows:
            raise KeyError(f"{self.path}: no messages on channel '{channel}'")
        return pd.DataFrame(rows)

    def tables(self):
        """{channel: table(channel)} for every channel in the log."""
        return {c: self.table(c) for c in self.channels()}


def decode_image(message):
    """A camera_image_t's pixels as a numpy array (height x width, or x 3 in BGR order)."""
    pixels = np.frombuffer(bytes(message.data), dtype=np.uint8)
    shape = (message.height, message.width) if message.channels == 1 else (message.height, message.width, message.channels)
    return pixels.reshape(shape)
