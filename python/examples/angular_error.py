"""The demo's angular_error plot from a Vine log in a few lines (docs/python.md).

    .venv/bin/python python/examples/angular_error.py data/logs/fig19_grow_to_light.lcmlog out.png
"""
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

from vine_tools import Log

log = Log(sys.argv[1])
status = log.table("VINE_SERVO_STATUS")              # one row per servo step, a column per field
calibrating = status.state == 1                      # servo_status_t.STATE_CALIBRATING
fig, ax = plt.subplots(figsize=(8, 3.5), layout="constrained")
ax.fill_between(status.t_s, 0, 1, where=calibrating, transform=ax.get_xaxis_transform(),
                color="0.85", label="calibrating (no error measured)")
ax.plot(status.t_s.where(~calibrating), status.angular_error_deg.where(~calibrating),
        label="optical axis to target")
ax.set(xlabel="time [s]", ylabel="angular error [deg]")
ax.legend()
fig.savefig(sys.argv[2])
