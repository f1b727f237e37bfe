"""Statistics of a multi-process run from its LCM log (lcm.EventLog): frame-to-command latency
and the processes' health. Shared by tests/system/*_test.py and bench/latency.py."""


def percentile(sorted_values, q):
    """The q-quantile of sorted values (nearest rank); 0 for none."""
    if not sorted_values:
        return 0.0
    rank = max(0, min(len(sorted_values) - 1, int(round(q * (len(sorted_values) - 1)))))
    return sorted_values[rank]


def summary(values):
    v = sorted(values)
    return {"count": len(v), "median": percentile(v, 0.5), "p99": percentile(v, 0.99), "max": v[-1] if v else 0.0}


def run_statistics(log_path, skip_s=2.0):
    """Latency [ms] per answered frame, from the first command answering it: `made` = the
    command's utime minus the frame's utime, `delivered` = lcm-logger's receive time minus
    the frame's utime; stages: frame -> received by lcm-logger (camera: rendering,
    publishing, transport; only if frames are logged), frame received -> command made
    (after_publication: the tracker and servo processes), frame -> feature published (tracker,
    camera stage included), feature -> command (servo). Health: per process, the last VINE_HEALTH message and the windows seen. The
    first `skip_s` after the first command are start-up and left out."""
    import lcm
    from vine_lcm import image_feature_t, pressure_command_t, process_health_t
    feature_utime, frame_received = {}, {}
    made, delivered, camera, stack, tracker, servo = [], [], [], [], [], []
    health = {}
    last_frame, first_command = 0, None
    for e in lcm.EventLog(log_path, "r"):
        if e.channel == "VINE_CAMERA":  # utime: the first field after the 8-byte fingerprint
            frame_received[int.from_bytes(e.data[8:16], "big", signed=True)] = e.timestamp
        elif e.channel == "VINE_FEATURE":
            f = image_feature_t.decode(e.data)
            feature_utime[f.frame_utime] = f.utime
        elif e.channel == "VINE_PRESSURE_CMD":
            c = pressure_command_t.decode(e.data)
            first_command = first_command or c.utime
            if c.answered_frame_utime > last_frame:  # the first command answering a frame
                last_frame = c.answered_frame_utime
                if c.utime - first_command < skip_s * 1e6:
                    continue
                made.append((c.utime - c.answered_frame_utime) / 1000.0)
                delivered.append((e.timestamp - c.answered_frame_utime) / 1000.0)
                if c.answered_frame_utime in feature_utime:
                    f_utime = feature_utime[c.answered_frame_utime]
                    tracker.append((f_utime - c.answered_frame_utime) / 1000.0)
                    if c.answered_frame_utime in frame_received:
                        received = frame_received[c.answered_frame_utime]
                        camera.append((received - c.answered_frame_utime) / 1000.0)
                        stack.append((c.utime - received) / 1000.0)
                    servo.append((c.utime - f_utime) / 1000.0)
        elif e.channel == "VINE_HEALTH":
            h = process_health_t.decode(e.data)
            health.setdefault(h.process, []).append(h)
    return {"latency_ms": {"made": summary(made), "delivered": summary(delivered),
                           "camera": summary(camera), "after_publication": summary(stack), "tracker": summary(tracker), "servo": summary(servo)},
            "health": health}


def lateness(health_messages, skip=2):
    """Periodic-step lateness [us] over a process's health windows (the first `skip` are
    start-up): mean of the window means, largest window p99, largest maximum."""
    h = health_messages[skip:] or health_messages
    return {"windows": len(h),
            "mean_us": sum(m.lateness_mean_us for m in h) / max(1, len(h)),
            "p99_us": max((m.lateness_p99_us for m in h), default=0.0),
            "max_us": max((m.lateness_max_us for m in h), default=0.0),
            "step_rate_hz": sum(m.step_rate_hz for m in h) / max(1, len(h)),
            "min_real_time_factor": min((m.real_time_factor for m in h), default=1.0),
            "overruns": max((m.overruns_total for m in h), default=0)}
