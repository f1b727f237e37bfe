# vine-valves on the robot: the valve board (firmware/valve_board) on its USB serial link.
# The link budget is checked at start (docs/valve_board_protocol.md): at 500 Hz the frames
# need 14 % and 17 % of 500000 baud. The firmware must be built with the same rate
# (-DVB_BAUD=500000UL).
robot: ../robot.yaml              # limits: sPAMs 13.8 kPa, main tube 20.7 kPa
backend: serial
serial: {device: /dev/vine-valves, baud: 500000}   # udev link (docs/bringup.md)
loop_rate_hz: 500
realtime_priority: 20             # SCHED_FIFO (rtprio limit or CAP_SYS_NICE: docs/bringup.md)
state_rate_hz: 100
watchdog:
  hold_after_ms: 250
  vent_after_ms: 1000
sensor_timeout_ms: 50
overpressure_margin_kpa: 1.0
main_tube_safe_kpa: 5.0
spam_gains: {kp_per_kpa: 0.4, ki_per_kpa_s: 0.8, integral_reset_kpa: 0.1}
main_tube_gains: {kp_per_kpa: 0.4, ki_per_kpa_s: 0.8, integral_reset_kpa: 0.1}
