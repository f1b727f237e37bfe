"""Vine's LCM messages as Foxglove topics: one mapping for the MCAP export (mcap_export.py)
and the live WebSocket bridge (bridge.py).

Every LCM channel becomes a topic of the same name with one message per LCM message:
  VINE_CAMERA            foxglove.RawImage (bgr8 / mono8), frame "camera"
  every other channel    JSON with a JSON schema made from the LCM type (plottable fields:
                         VINE_PRESSURE_STATE.measured_spam_pressure_kpa[0], ...)
and, derived from them:
  /vine/feature          foxglove.ImageAnnotations on the camera image: the designated
                         feature (green circle, red when lost) and the desired feature s*
  /tf                    foxglove.FrameTransforms base -> tip (the model's tip pose from the
                         measured pressures and alpha) -> camera (rotated by the servo's
                         beta about the optical axis, Eq. 36)
                         and, from the simulator (VINE_SIM_BODY), base -> true_tip ->
                         true_camera: the true tip's position is the backbone's last node;
                         its optical axis (tip z) is the tangent at that node, estimated
                         from the last two segments (true_tip_tangent: exact on a circular
                         arc of equal segments, else off by about half the change of bend
                         over them); its roll about that axis follows the model's convention
                         (no twist: the rotation about z x tangent, as libvine's R_BaseTip),
                         because neither sim_truth_t nor sim_body_t carries the tube's
                         twist; true_camera is rotated by the simulator's true beta
                         (sim_truth_t) about the optical axis, as the model's camera
  /vine/shape            foxglove.SceneUpdate in frame base: the model's backbone (line
                         strip), the simulator's true tip (sphere) and its path so far, and
                         the true body (VINE_SIM_BODY's backbone nodes)
The model's shapes come from a ModelShapes callable (model.py), so the same robot model as
the C++ side is used (libvine through `vine kinematics fk`).
"""
import json
import math

import foxglove
from foxglove.channels import (FrameTransformsChannel, ImageAnnotationsChannel, RawImageChannel,
                               SceneUpdateChannel)
from foxglove.messages import (CircleAnnotation, Color, FrameTransform, FrameTransforms, ImageAnnotations,
                               LinePrimitive, LinePrimitiveLineType, Point2, Point3, Pose, Quaternion,
                               RawImage, SceneEntity, SceneUpdate, SpherePrimitive, Timestamp, Vector3)

from .types import message_types

CAMERA_CHANNEL = "VINE_CAMERA"
FEATURE_TOPIC = "/vine/feature"
TF_TOPIC = "/tf"
SHAPE_TOPIC = "/vine/shape"
BASE_FRAME, TIP_FRAME, CAMERA_FRAME = "base", "tip", "camera"
TRUE_TIP_FRAME, TRUE_CAMERA_FRAME = "true_tip", "true_camera"

# Colour-blind-safe (Okabe-Ito) for the annotations and the scene.
_GREEN = Color(r=0.0, g=0.62, b=0.45, a=1.0)
_VERMILLION = Color(r=0.84, g=0.37, b=0.0, a=1.0)
_BLUE = Color(r=0.0, g=0.45, b=0.70, a=1.0)
_ORANGE = Color(r=0.90, g=0.62, b=0.0, a=1.0)

_JSON_TYPES = {"int8_t": "integer", "int16_t": "integer", "int32_t": "integer", "int64_t": "integer",
               "byte": "integer", "float": "number", "double": "number", "boolean": "boolean", "string": "string"}


def json_schema(cls):
    """A JSON schema of an lcm-gen Python class (nested types and arrays included)."""
    properties = {}
    for name, typename, dims in zip(cls.__slots__, cls.__typenames__, cls.__dimensions__):
        if typename in _JSON_TYPES:
            item = {"type": _JSON_TYPES[typename]}
        else:
            package, _, type_name = typename.rpartition(".")
            item = json_schema(getattr(__import__(package), type_name))
        for _ in dims or []:
            item = {"type": "array", "items": item}
        properties[name] = item
    return {"type": "object", "title": f"vine_lcm.{cls.__name__}", "properties": properties}


def to_json(message):
    """A decoded LCM message as plain JSON values (bytes fields as lists of ints)."""
    out = {}
    for name in message.__slots__:
        out[name] = _json_value(getattr(message, name))
    return out


def _json_value(value):
    if isinstance(value, (list, tuple)):
        return [_json_value(v) for v in value]
    if isinstance(value, (bytes, bytearray)):
        return list(value)
    if hasattr(value, "__slots__"):
        return to_json(value)
    return value


def timestamp(utime):
    return Timestamp(sec=int(utime // 1_000_000), nsec=int(utime % 1_000_000) * 1000)


def quaternion_xyzw(R):
    """Unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method)."""
    import numpy as np
    R = np.asarray(R, dtype=float)
    t = np.trace(R)
    if t > 0:
        s = 2.0 * np.sqrt(1.0 + t)
        return ((R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s)
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
    q = [0.0, 0.0, 0.0, 0.0]
    q[i] = 0.25 * s
    q[j] = (R[j, i] + R[i, j]) / s
    q[k] = (R[k, i] + R[i, k]) / s
    q[3] = (R[k, j] - R[j, k]) / s
    return tuple(q)


def _sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def _unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return tuple(x / n for x in v) if n > 0.0 else None


def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def true_tip_tangent(nodes):
    """The backbone's unit tangent at its last node (base frame) from its last two segments:
    the last chord turned on by half the angle between the last two chords (on a circular arc
    of equal chords the tangent at the end is exactly that). None for fewer than two nodes."""
    last = _unit(_sub(nodes[-1], nodes[-2])) if len(nodes) >= 2 else None
    if last is None or len(nodes) < 3:
        return last
    before = _unit(_sub(nodes[-2], nodes[-3]))
    axis = _unit(_cross(before, last)) if before else None
    if axis is None:   # straight (or a repeated node): the chord is the tangent
        return last
    half = 0.5 * math.atan2(math.sqrt(sum(x * x for x in _cross(before, last))), _dot(before, last))
    turned = _cross(axis, last)   # axis is perpendicular to last: Rodrigues without its third term
    return _unit(tuple(c * math.cos(half) + t * math.sin(half) for c, t in zip(last, turned)))


def untwisted_quaternion(tangent):
    """(x, y, z, w) of the rotation taking base z to `tangent` about z x tangent (no twist: the
    convention of libvine's R_BaseTip, a rotation by theta about (-sin phi, cos phi, 0))."""
    axis = (-tangent[1], tangent[0], 0.0)
    sin_theta = math.hypot(axis[0], axis[1])
    theta = math.atan2(sin_theta, tangent[2])
    if sin_theta < 1e-12:   # along +z (or -z: a half turn about x)
        return (0.0, 0.0, 0.0, 1.0) if tangent[2] > 0 else (1.0, 0.0, 0.0, 0.0)
    k = math.sin(0.5 * theta) / sin_theta
    return (axis[0] * k, axis[1] * k, 0.0, math.cos(0.5 * theta))


class FoxgloveTopics:
    """Turns Vine LCM messages into Foxglove messages on `context`'s sinks (an MCAP writer or
    a WebSocket server). `model` maps (alpha, pressures_kpa) to a shape (model.py), or None:
    then no /tf and no model backbone. `desired_px` is s* in pixels (None: not drawn)."""

    def __init__(self, context, model=None, desired_px=None, model_period_us=33_333):
        self._context = context
        self._model_period_us = model_period_us   # model shapes at most at camera rate
        self._last_model_utime = None
        self._model = model
        self._desired_px = desired_px
        self._types = message_types()
        self._json_channels = {}
        self._image = RawImageChannel(CAMERA_CHANNEL, context=context)
        self._feature = ImageAnnotationsChannel(FEATURE_TOPIC, context=context)
        self._tf = FrameTransformsChannel(TF_TOPIC, context=context)
        self._shape = SceneUpdateChannel(SHAPE_TOPIC, context=context)
        self._alpha = None
        self._beta_rad = 0.0
        self._true_beta_rad = 0.0
        self._truth_path = []
        self.counts = {}       # topic -> messages logged
        self.dropped = {}      # LCM channel -> messages that failed decoding

    def _count(self, topic):
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def handle(self, channel, log_time_ns, data):
        """One encoded LCM message received at log_time_ns (ns since the epoch)."""
        cls = self._types.get(bytes(data[:8]))
        try:
            message = cls.decode(bytes(data)) if cls else None
        except Exception:   # lcm-gen's decoders raise ValueError or struct.error
            message = None
        if message is None:
            self.dropped[channel] = self.dropped.get(channel, 0) + 1
            return
        if channel == CAMERA_CHANNEL:
            self._log_image(message, log_time_ns)
        else:
            self._log_json(channel, cls, message, log_time_ns)
        self._derive(cls.__name__, message, log_time_ns)

    def _log_image(self, m, log_time_ns):
        encoding = "mono8" if m.channels == 1 else "bgr8"
        self._image.log(RawImage(timestamp=timestamp(m.utime), frame_id=CAMERA_FRAME, width=m.width,
                                 height=m.height, encoding=encoding, step=m.width * m.channels,
                                 data=bytes(m.data)), log_time=log_time_ns)
        self._count(CAMERA_CHANNEL)

    def _log_json(self, channel, cls, message, log_time_ns):
        ch = self._json_channels.get(channel)
        if ch is None:
            ch = foxglove.Channel(channel, schema=json_schema(cls), message_encoding="json", context=self._context)
            self._json_channels[channel] = ch
        ch.log(json.dumps(to_json(message)).encode(), log_time=log_time_ns)
        self._count(channel)

    def _derive(self, type_name, m, log_time_ns):
        if type_name == "image_feature_t":
            self._log_feature(m, log_time_ns)
        elif type_name == "growth_state_t":
            self._alpha = m.alpha
        elif type_name == "servo_status_t":
            self._beta_rad = m.beta_rad
        elif type_name == "pressure_state_t" and self._model is not None and self._alpha is not None:
            self._log_model(m, log_time_ns)
        elif type_name == "sim_truth_t":
            self._true_beta_rad = m.beta_rad
            self._log_truth(m, log_time_ns)
        elif type_name == "sim_body_t":
            self._log_true_body(m, log_time_ns)

    def _log_feature(self, m, log_time_ns):
        circles = [CircleAnnotation(timestamp=timestamp(m.frame_utime), position=Point2(x=m.pixel_uv[0], y=m.pixel_uv[1]),
                                    diameter=24.0, thickness=3.0, outline_color=_GREEN if m.valid else _VERMILLION)]
        if self._desired_px is not None:
            circles.append(CircleAnnotation(timestamp=timestamp(m.frame_utime),
                                            position=Point2(x=self._desired_px[0], y=self._desired_px[1]),
                                            diameter=10.0, thickness=2.0, outline_color=_BLUE))
        self._feature.log(ImageAnnotations(circles=circles), log_time=log_time_ns)
        self._count(FEATURE_TOPIC)

    def _log_model(self, m, log_time_ns):
        if self._last_model_utime is not None and m.utime - self._last_model_utime < self._model_period_us:
            return
        self._last_model_utime = m.utime
        shape = self._model(self._alpha, [max(p, 0.0) for p in m.measured_spam_pressure_kpa])
        if shape is None:
            return
        stamp = timestamp(m.utime)
        self._log_tip_and_camera(stamp, (TIP_FRAME, CAMERA_FRAME), shape.tip_m, quaternion_xyzw(shape.R_BaseTip),
                                 self._beta_rad, log_time_ns)
        self._log_backbone(stamp, "model_backbone", shape.backbone_m, 0.01, _BLUE, log_time_ns)

    def _log_tip_and_camera(self, stamp, frames, tip_m, tip_xyzw, beta_rad, log_time_ns):
        """/tf base -> frames[0] (at tip_m, rotated by tip_xyzw) -> frames[1] (beta about z, Eq. 36)."""
        half = 0.5 * beta_rad
        self._tf.log(FrameTransforms(transforms=[
            FrameTransform(timestamp=stamp, parent_frame_id=BASE_FRAME, child_frame_id=frames[0],
                           translation=Vector3(x=tip_m[0], y=tip_m[1], z=tip_m[2]),
                           rotation=Quaternion(**dict(zip("xyzw", tip_xyzw)))),
            FrameTransform(timestamp=stamp, parent_frame_id=frames[0], child_frame_id=frames[1],
                           translation=Vector3(x=0.0, y=0.0, z=0.0),
                           rotation=Quaternion(x=0.0, y=0.0, z=math.sin(half), w=math.cos(half)))]),
            log_time=log_time_ns)
        self._count(TF_TOPIC)

    def _log_backbone(self, stamp, entity_id, points_m, thickness_m, colour, log_time_ns):
        line = LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=thickness_m, color=colour,
                             points=[Point3(x=p[0], y=p[1], z=p[2]) for p in points_m])
        self._shape.log(SceneUpdate(entities=[SceneEntity(timestamp=stamp, frame_id=BASE_FRAME, id=entity_id,
                                                          lines=[line])]), log_time=log_time_ns)
        self._count(SHAPE_TOPIC)

    def _log_truth(self, m, log_time_ns):
        stamp = timestamp(m.utime)
        tip = tuple(m.tip_position_m)
        if not self._truth_path or math.dist(self._truth_path[-1], tip) > 0.002:   # a point every 2 mm
            self._truth_path.append(tip)
        sphere = SpherePrimitive(pose=Pose(position=Vector3(x=tip[0], y=tip[1], z=tip[2]),
                                           orientation=Quaternion(x=0.0, y=0.0, z=0.0, w=1.0)),
                                 size=Vector3(x=0.02, y=0.02, z=0.02), color=_ORANGE)
        path = LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=0.004, color=_ORANGE,
                             points=[Point3(x=p[0], y=p[1], z=p[2]) for p in self._truth_path])
        self._shape.log(SceneUpdate(entities=[SceneEntity(timestamp=stamp, frame_id=BASE_FRAME, id="true_tip",
                                                          spheres=[sphere], lines=[path])]), log_time=log_time_ns)
        self._count(SHAPE_TOPIC)

    def _log_true_body(self, m, log_time_ns):
        nodes = [tuple(p) for p in m.node_position_m[:max(0, min(m.node_count, len(m.node_position_m)))]]
        tangent = true_tip_tangent(nodes)
        if tangent is None:
            return
        stamp = timestamp(m.utime)
        self._log_tip_and_camera(stamp, (TRUE_TIP_FRAME, TRUE_CAMERA_FRAME), nodes[-1], untwisted_quaternion(tangent),
                                 self._true_beta_rad, log_time_ns)
        self._log_backbone(stamp, "true_body", nodes, 0.008, _ORANGE, log_time_ns)
