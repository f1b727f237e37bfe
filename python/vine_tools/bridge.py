"""vine-foxglove-bridge: the robot's LCM channels served live over the Foxglove WebSocket
protocol (foxglove-sdk), with the same topics as `vine export` (foxglove_topics.py): open
Foxglove, connect to ws://HOST:8765 and see the tip camera with the feature and s*, the
pressures, the servo state and the robot's shape in 3-D.

    vine-foxglove-bridge [--lcm-url URL] [--host 127.0.0.1] [--port 8765] [--robot config/robot.yaml]

It only listens (never publishes on LCM). The model's shape needs the vine tool (--vine, else
`vine` on PATH, else the source tree's build/bin/vine); without it, no /tf and no model backbone.
Stops on SIGINT or SIGTERM.
"""
import argparse
import os
import select
import shutil
import signal
import sys
import time

import foxglove
import lcm

from .foxglove_topics import FoxgloveTopics
from .mcap_export import parse_pixel
from .model import ModelShapes


def find_vine(explicit):
    if explicit:
        return explicit
    here = os.path.dirname(os.path.abspath(__file__))
    for candidate in (shutil.which("vine"), os.path.join(here, "..", "..", "build", "bin", "vine")):
        if candidate and os.access(candidate, os.X_OK):
            return os.path.abspath(candidate)
    return None


def main(argv=None):
    parser = argparse.ArgumentParser(prog="vine-foxglove-bridge", description=__doc__.split("\n\n")[0])
    parser.add_argument("--lcm-url", default=os.environ.get("LCM_DEFAULT_URL", ""),
                        help="LCM URL (default: $LCM_DEFAULT_URL, else LCM's own default)")
    parser.add_argument("--host", default="127.0.0.1", help="address the WebSocket server listens on")
    parser.add_argument("--port", type=int, default=8765, help="its port (0: any free port, printed)")
    parser.add_argument("--robot", help="robot YAML of the model (the tip frames and backbone)")
    parser.add_argument("--vine", help="the vine tool (the model's kinematics)")
    parser.add_argument("--desired-px", type=parse_pixel, default=(319.5, 239.5),
                        help="s* in pixels, drawn on the image (default the principal point of "
                             "config/cameras/tip_fisheye_170.yaml)")
    args = parser.parse_args(argv)

    vine = find_vine(args.vine) if args.robot else None
    if args.robot and not vine:
        parser.error("--robot needs the vine tool: give --vine PATH")
    model = ModelShapes(vine, args.robot) if vine else None
    context = foxglove.Context()
    topics = FoxgloveTopics(context, model=model, desired_px=args.desired_px)
    server = foxglove.start_server(name="vine", host=args.host, port=args.port, context=context)
    bus = lcm.LCM(args.lcm_url) if args.lcm_url else lcm.LCM()
    bus.subscribe(".*", lambda channel, data: topics.handle(channel, time.time_ns(), data))
    print(f"vine-foxglove-bridge: ws://{args.host}:{server.port} (model: {'yes' if model else 'no'})", flush=True)

    running = [True]

    def stop(*_):
        running[0] = False

    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    try:
        while running[0]:   # select retries after a signal's handler has run (PEP 475)
            if select.select([bus.fileno()], [], [], 0.1)[0]:
                bus.handle()
    finally:
        server.stop()
        if model:
            model.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
