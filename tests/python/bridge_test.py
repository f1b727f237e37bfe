#!/usr/bin/env python3
"""vine-foxglove-bridge as a user runs it, over udpm inside a private network namespace the
test makes: a Foxglove WebSocket client (subprotocol foxglove.sdk.v1, the SDK's name for the Foxglove WebSocket protocol) sees the topics
advertised, subscribes to the camera, the feature, the pressures and /tf, and receives the
frames (decoded to the published pixels), the pressures (the published values), the feature
annotation and transforms from the model (the vine tool's kinematics).
Usage: bridge_test.py BUILD SOURCE"""
import asyncio
import json
import os
import signal
import struct
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "system"))
from netns import run_test_in_netns  # noqa: E402

URL = "udpm://239.255.76.67:7667?ttl=0"
PORT = 18765
WANT = {"VINE_CAMERA": 3, "VINE_PRESSURE_STATE": 3, "/vine/feature": 2, "/tf": 2}


def publish_until(stop, lc, types):
    camera_image_t, pressure_state_t, growth_state_t, image_feature_t = types
    k = 0
    while not stop.is_set():
        image = camera_image_t()
        image.utime, image.sequence, image.width, image.height, image.channels = k * 50_000, k, 32, 24, 3
        image.data = bytes((i + k) % 256 for i in range(32 * 24 * 3))
        image.data_size = len(image.data)
        lc.publish("VINE_CAMERA", image.encode())
        g = growth_state_t()
        g.utime, g.alpha = k * 50_000, 0.8
        lc.publish("VINE_GROWTH_STATE", g.encode())
        p = pressure_state_t()
        p.utime = k * 50_000
        p.measured_spam_pressure_kpa = [1.5, 2.5, 3.5 + k]
        lc.publish("VINE_PRESSURE_STATE", p.encode())
        f = image_feature_t()
        f.utime, f.frame_utime, f.sequence, f.valid, f.pixel_uv = k * 50_000, k * 50_000, k, True, [100.0, 80.0]
        lc.publish("VINE_FEATURE", f.encode())
        k += 1
        time.sleep(0.05)


async def client(received, decoders):
    import websockets
    from mcap.records import Schema
    from mcap_protobuf.decoder import DecoderFactory
    factory = DecoderFactory()
    async with websockets.connect(f"ws://127.0.0.1:{PORT}", subprotocols=["foxglove.sdk.v1"],
                                  max_size=None) as ws:
        subscribed, by_subscription, next_id = set(), {}, 1
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and any(len(received.get(t, [])) < n for t, n in WANT.items()):
            try:
                frame = await asyncio.wait_for(ws.recv(), timeout=1.0)
            except asyncio.TimeoutError:
                continue
            if isinstance(frame, str):
                op = json.loads(frame)
                if op.get("op") != "advertise":
                    continue
                subscriptions = []
                for ch in op["channels"]:
                    if ch["topic"] in WANT and ch["topic"] not in subscribed:
                        subscribed.add(ch["topic"])
                        by_subscription[next_id] = ch
                        if ch["encoding"] == "protobuf":
                            import base64
                            schema = Schema(id=ch["id"], name=ch["schemaName"], encoding="protobuf",
                                            data=base64.b64decode(ch["schema"]))
                            decoders[ch["topic"]] = factory.decoder_for("protobuf", schema)
                        subscriptions.append({"id": next_id, "channelId": ch["id"]})
                        next_id += 1
                if subscriptions:
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": subscriptions}))
            elif frame[0] == 0x01:   # message data: opcode, subscription id, log time, payload
                subscription, _log_time = struct.unpack_from("<IQ", frame, 1)
                ch = by_subscription[subscription]
                payload = frame[13:]
                decoded = decoders[ch["topic"]](payload) if ch["topic"] in decoders else json.loads(payload)
                received.setdefault(ch["topic"], []).append(decoded)


def inner(build_dir, source_dir):
    import lcm
    sys.path.insert(0, os.path.join(build_dir, "lcmtypes", "python"))
    from vine_lcm import camera_image_t, growth_state_t, image_feature_t, pressure_state_t
    bridge = subprocess.Popen([os.path.join(source_dir, ".venv", "bin", "vine-foxglove-bridge"), "--lcm-url", URL,
                               "--port", str(PORT), "--robot", os.path.join(source_dir, "config", "robot.yaml"),
                               "--vine", os.path.join(build_dir, "bin", "vine")],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                              env=dict(os.environ, VINE_LCM_PYTHON_PATH=os.path.join(build_dir, "lcmtypes", "python")))
    stop = threading.Event()
    try:
        assert "ws://" in bridge.stdout.readline(), bridge.stderr.read() if bridge.poll() is not None else ""
        publisher = threading.Thread(target=publish_until, args=(stop, lcm.LCM(URL),
                                     (camera_image_t, pressure_state_t, growth_state_t, image_feature_t)))
        publisher.start()
        received = {}
        asyncio.run(client(received, {}))
    finally:
        stop.set()
        bridge.send_signal(signal.SIGTERM)
        out, err = bridge.communicate(timeout=20)
    for topic, n in WANT.items():
        assert len(received.get(topic, [])) >= n, (topic, {t: len(v) for t, v in received.items()}, err[-2000:])
    for image in received["VINE_CAMERA"]:
        assert (image.width, image.height, image.encoding, image.frame_id) == (32, 24, "bgr8", "camera"), image
        k = image.data[0]
        assert image.data == bytes((i + k) % 256 for i in range(32 * 24 * 3))
    for state in received["VINE_PRESSURE_STATE"]:
        assert state["measured_spam_pressure_kpa"][:2] == [1.5, 2.5], state
    circle = received["/vine/feature"][0].circles[0]
    assert (circle.position.x, circle.position.y) == (100.0, 80.0), circle
    chain = {t.child_frame_id: t.parent_frame_id for t in received["/tf"][0].transforms}
    assert chain == {"tip": "base", "camera": "tip"}, chain
    assert bridge.returncode == 0, (bridge.returncode, err[-2000:])
    print("ok:", {t: len(v) for t, v in received.items()})


if __name__ == "__main__":
    run_test_in_netns("foxglove", __file__, inner, timeout_s=120)
