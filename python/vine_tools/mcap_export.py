"""`vine export LOG --mcap OUT.mcap` (the vine tool runs this module): a Vine LCM log as an
MCAP file that Foxglove opens, written with foxglove-sdk's MCAP writer (topics:
foxglove_topics.py). Exit 0 with a JSON summary on stdout; 2 for bad input (a log that cannot
be read, a truncated log without --accept-truncated), with nothing written.

    python -m vine_tools.mcap_export LOG --mcap OUT.mcap [--vine build/bin/vine --robot config/robot.yaml]
"""
import argparse
import json
import os
import sys

import foxglove

from .foxglove_topics import FoxgloveTopics
from .log import EventReader
from .model import ModelShapes


def parse_pixel(text):
    try:
        u, v = (float(x) for x in text.split(","))
        return (u, v)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected U,V in pixels, got '{text}'")


def export(log_path, mcap_path, model=None, desired_px=None, accept_truncated=False):
    """Writes mcap_path (atomically) and returns the summary dict. Raises ValueError for bad input."""
    reader = EventReader(log_path)
    temporary = mcap_path + ".tmp"
    context = foxglove.Context()
    writer = foxglove.open_mcap(temporary, allow_overwrite=True, context=context)
    topics = FoxgloveTopics(context, model=model, desired_px=desired_px)
    try:
        for e in reader:
            topics.handle(e.channel, e.timestamp * 1000, e.data)
    except ValueError:   # the log cannot be opened
        writer.close()
        os.remove(temporary)
        raise
    writer.close()
    events, defect = reader.events, reader.defect
    if defect and not accept_truncated:
        os.remove(temporary)
        raise ValueError(defect + " (--accept-truncated exports the events before it)")
    if events == 0:
        os.remove(temporary)
        raise ValueError(f"{log_path}: no events")
    os.replace(temporary, mcap_path)
    summary = {"log": log_path, "mcap": mcap_path, "events": events, "topics": topics.counts,
               "dropped": topics.dropped, "model": model is not None}
    if defect:
        summary["warning"] = defect
    return summary


def main(argv=None):
    parser = argparse.ArgumentParser(prog="vine export", description=__doc__.split("\n\n")[0])
    parser.add_argument("log", help="Vine LCM log")
    parser.add_argument("--mcap", required=True, help="MCAP file to write")
    parser.add_argument("--vine", help="the vine tool (the model's shapes and /tf come from its kinematics)")
    parser.add_argument("--robot", help="robot YAML of the model (with --vine)")
    parser.add_argument("--desired-px", type=parse_pixel, help="s* in pixels, drawn on the image (U,V)")
    parser.add_argument("--accept-truncated", action="store_true",
                        help="a truncated or corrupt log: export the events before the defect")
    args = parser.parse_args(argv)
    if bool(args.vine) != bool(args.robot):
        parser.error("--vine and --robot go together")
    model = ModelShapes(args.vine, args.robot) if args.vine else None
    try:
        summary = export(args.log, args.mcap, model, args.desired_px, args.accept_truncated)
    except ValueError as error:
        print(f"vine export: error: {error}", file=sys.stderr)
        return 2
    finally:
        if model:
            model.close()
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
