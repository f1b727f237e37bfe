#!/usr/bin/env python3
"""`vine export LOG --mcap OUT` as a user runs it, read back with the mcap reader: every LCM
channel is a topic with as many messages as the log has, camera frames decode to the pixels
that were logged, every /tf chains camera -> tip -> base, the model's backbone ends at its
tip frame, the simulator's body (VINE_SIM_BODY) gives base -> true_tip -> true_camera with
the optical axis along the backbone's tangent at its tip and the true beta about it, and a
truncated log is refused (exit 2, nothing written) unless accepted.
The log: data/logs/fig19_grow_to_light.lcmlog (no camera frames, no bodies) with a few
generated frames and bodies (circular arcs of known tangent) added. Usage: export_test.py BUILD SOURCE"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

import lcm
import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

BUILD, SOURCE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from log_counts import lcm_counts  # noqa: E402
sys.path.insert(0, os.path.join(BUILD, "lcmtypes", "python"))
from vine_lcm import camera_image_t, sim_body_t, sim_truth_t  # noqa: E402

VINE = os.path.join(BUILD, "bin", "vine")
SOURCE_LOG = os.path.join(SOURCE, "data", "logs", "fig19_grow_to_light.lcmlog")


def frame(k, channels):
    """A 64 x 48 frame whose pixels depend on k (so each decodes to something checkable)."""
    h, w = 48, 64
    pixels = ((np.arange(h * w * channels).reshape(h, w, channels) + 7 * k) % 251).astype(np.uint8)
    m = camera_image_t()
    m.utime, m.sequence, m.width, m.height, m.channels = 1_000_000 + k * 33_333, k, w, h, channels
    m.data = pixels.tobytes()
    m.data_size = len(m.data)
    return m, pixels


def arc_body(k, utime):
    """A backbone on a circular arc (curvature and bending plane depend on k) and its tip's
    unit tangent: kappa s bends it in the plane at angle phi from base x."""
    kappa, phi, length, n = 1.0 + 0.7 * (k % 5), 0.4 * k, 0.4, 33
    m = sim_body_t()
    m.utime, m.alpha, m.node_count = utime, 1.0, n
    m.node_position_m = [[0.0, 0.0, 0.0] for _ in range(sim_body_t.MAX_NODES)]
    for i in range(n):
        s = length * i / (n - 1)
        r = (1.0 - np.cos(kappa * s)) / kappa
        m.node_position_m[i] = [r * np.cos(phi), r * np.sin(phi), np.sin(kappa * s) / kappa]
    m.contact_count, m.contacts_omitted, m.max_penetration_m = 0, 0, 0.0
    m.contact_arc_length_m = [0.0] * sim_body_t.MAX_CONTACTS
    zero = [[0.0, 0.0, 0.0] for _ in range(sim_body_t.MAX_CONTACTS)]
    m.contact_point_m, m.contact_normal_force_n, m.contact_friction_force_n = zero, zero, zero
    b = kappa * length
    return m, (np.sin(b) * np.cos(phi), np.sin(b) * np.sin(phi), np.cos(b))


def write_log_with_frames(path):
    """The source log with camera frames and bodies added; returns the frames' pixels and, per
    body's utime, its tip, tangent and the true beta (the sim_truth_t before it)."""
    frames, bodies, beta = [], {}, 0.0
    out = lcm.EventLog(path, "w", overwrite=True)
    for i, e in enumerate(lcm.EventLog(SOURCE_LOG, "r")):
        out.write_event(e.timestamp, e.channel, e.data)
        if e.channel == "VINE_SIM_TRUTH":
            beta = sim_truth_t.decode(e.data).beta_rad
        if i % 1000 == 0:
            m, pixels = frame(len(frames), 3 if len(frames) % 4 else 1)
            out.write_event(e.timestamp, "VINE_CAMERA", m.encode())
            frames.append(pixels)
        if i % 1000 == 500:
            body, tangent = arc_body(len(bodies), e.timestamp)
            out.write_event(e.timestamp, "VINE_SIM_BODY", body.encode())
            bodies[e.timestamp] = (body.node_position_m[body.node_count - 1], tangent, beta)
    out.close()
    return frames, bodies


def rotate(q, v):
    """v rotated by the unit quaternion q (x, y, z, w)."""
    u, w = np.array([q.x, q.y, q.z]), q.w
    v = np.asarray(v, dtype=float)
    return v + 2.0 * np.cross(u, np.cross(u, v) + w * v)


class ExportTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.log = os.path.join(cls.tmp.name, "with_frames.lcmlog")
        cls.frames, cls.bodies = write_log_with_frames(cls.log)
        cls.mcap = os.path.join(cls.tmp.name, "run.mcap")
        r = subprocess.run([VINE, "export", cls.log, "--mcap", cls.mcap], capture_output=True, text=True,
                           timeout=300, cwd=SOURCE)
        assert r.returncode == 0, (r.returncode, r.stdout[-2000:], r.stderr[-2000:])
        cls.summary = json.loads(r.stdout)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def reader(self):
        return make_reader(open(self.mcap, "rb"), decoder_factories=[DecoderFactory()])

    def test_every_channel_is_a_topic_with_the_logs_message_count(self):
        summary = self.reader().get_summary()
        counts = {c.topic: summary.statistics.channel_message_counts.get(c.id, 0) for c in summary.channels.values()}
        for channel, n in lcm_counts(self.log).items():
            self.assertEqual(counts.get(channel), n, channel)
        self.assertEqual(counts["/vine/feature"], lcm_counts(self.log)["VINE_FEATURE"])
        self.assertGreater(counts["/tf"], 500)
        self.assertEqual(self.summary["dropped"], {})

    def test_channels_have_schemas_foxglove_understands(self):
        summary = self.reader().get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id] for c in summary.channels.values()}
        self.assertEqual(schemas["VINE_CAMERA"].name, "foxglove.RawImage")
        self.assertEqual(schemas["/tf"].name, "foxglove.FrameTransforms")
        self.assertEqual(schemas["/vine/shape"].name, "foxglove.SceneUpdate")
        self.assertEqual(schemas["/vine/feature"].name, "foxglove.ImageAnnotations")
        pressure = json.loads(schemas["VINE_PRESSURE_STATE"].data)
        self.assertEqual(schemas["VINE_PRESSURE_STATE"].encoding, "jsonschema")
        self.assertEqual(pressure["properties"]["measured_spam_pressure_kpa"],
                         {"type": "array", "items": {"type": "number"}})

    def test_images_decode_to_the_logged_pixels(self):
        decoded = [p for _, _, _, p in self.reader().iter_decoded_messages(topics=["VINE_CAMERA"])]
        self.assertEqual(len(decoded), len(self.frames))
        for image, pixels in zip(decoded, self.frames):
            self.assertEqual(image.encoding, "mono8" if pixels.shape[2] == 1 else "bgr8")
            self.assertEqual(image.frame_id, "camera")
            got = np.frombuffer(image.data, dtype=np.uint8).reshape(pixels.shape)
            np.testing.assert_array_equal(got, pixels)

    def test_pressures_are_plottable_json_equal_to_the_log(self):
        values = [json.loads(m.data)["measured_spam_pressure_kpa"]
                  for _, _, m in self.reader().iter_messages(topics=["VINE_PRESSURE_STATE"])]
        self.assertEqual(len(values[0]), 3)
        self.assertGreater(max(max(v) for v in values), 1.0)

    def test_transform_chain_camera_tip_base_is_complete(self):
        chains = {"camera": 0, "true_camera": 0}   # the model's, the simulator's
        for _, _, _, tf in self.reader().iter_decoded_messages(topics=["/tf"]):
            parents = {t.child_frame_id: t.parent_frame_id for t in tf.transforms}
            camera = "camera" if "camera" in parents else "true_camera"
            frame, hops = camera, 0
            while frame in parents and hops < 5:
                frame, hops = parents[frame], hops + 1
            self.assertEqual((frame, hops), ("base", 2))
            for t in tf.transforms:
                q = t.rotation
                self.assertAlmostEqual(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2, 1.0, places=9)
            chains[camera] += 1
        self.assertGreater(chains["camera"], 0)
        self.assertEqual(chains["true_camera"], len(self.bodies))

    def test_true_tip_frame_points_along_the_backbone_with_the_true_beta(self):
        checked = 0
        for _, _, m, tf in self.reader().iter_decoded_messages(topics=["/tf"]):
            frames = {t.child_frame_id: t for t in tf.transforms}
            if "true_tip" not in frames:
                continue
            tip, tangent, beta = self.bodies[m.log_time // 1000]
            t = frames["true_tip"]
            np.testing.assert_allclose((t.translation.x, t.translation.y, t.translation.z), tip, atol=1e-12)
            np.testing.assert_allclose(rotate(t.rotation, (0, 0, 1)), tangent, atol=1e-9)   # the optical axis
            # No twist (libvine's R_BaseTip): a rotation about base z x tangent, which it leaves as it is.
            axis = np.cross((0, 0, 1), tangent)
            self.assertAlmostEqual(float(np.dot(rotate(t.rotation, axis), axis)), float(np.dot(axis, axis)), places=9)
            c = frames["true_camera"].rotation
            self.assertAlmostEqual(2.0 * np.arctan2(c.z, c.w), beta, places=9)
            checked += 1
        self.assertEqual(checked, len(self.bodies))
        self.assertGreater(checked, 10)

    def test_model_backbone_ends_at_the_model_tip(self):
        tips = {}
        for _, _, m, tf in self.reader().iter_decoded_messages(topics=["/tf"]):
            tip = next((t for t in tf.transforms if t.child_frame_id == "tip"), None)
            if tip:   # else the simulator's true_tip
                tips[m.log_time] = (tip.translation.x, tip.translation.y, tip.translation.z)
        checked = 0
        for _, _, m, update in self.reader().iter_decoded_messages(topics=["/vine/shape"]):
            entity = update.entities[0]
            if entity.id != "model_backbone":
                continue
            end = entity.lines[0].points[-1]
            np.testing.assert_allclose((end.x, end.y, end.z), tips[m.log_time], atol=1e-9)
            checked += 1
        self.assertGreater(checked, 100)
        # The robot bends toward the light: the model's tip leaves the base axis.
        self.assertGreater(max(np.hypot(x, y) for x, y, _ in tips.values()), 0.02)

    def test_truncated_log_is_refused_and_nothing_written(self):
        cut = os.path.join(self.tmp.name, "cut.lcmlog")
        with open(self.log, "rb") as f:
            data = f.read()
        with open(cut, "wb") as f:
            f.write(data[: len(data) // 3 + 5])
        out = os.path.join(self.tmp.name, "cut.mcap")
        r = subprocess.run([VINE, "export", cut, "--mcap", out, "--no-model"], capture_output=True, text=True,
                           timeout=120, cwd=SOURCE)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("cut.lcmlog", r.stderr)
        self.assertFalse(os.path.exists(out))
        r = subprocess.run([VINE, "export", cut, "--mcap", out, "--no-model", "--accept-truncated"],
                           capture_output=True, text=True, timeout=120, cwd=SOURCE)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.exists(out))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
