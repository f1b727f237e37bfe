"""Messages per channel of an LCM log by LCM's own reader (the reference the tests compare with)."""
import lcm


def lcm_counts(path):
    counts = {}
    for e in lcm.EventLog(path, "r"):
        counts[e.channel] = counts.get(e.channel, 0) + 1
    return counts
