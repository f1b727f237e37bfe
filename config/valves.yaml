# vine-valves: the pressure controller. Limits come from the robot file.
robot: robot.yaml                 # relative to this file
backend: sim                      # sim (VINE_VALVE_OUTPUT / VINE_SENSOR_PRESSURES) | serial
serial: {device: /dev/ttyACM0, baud: 115200}   # the valve board (docs/valve_board_protocol.md)
loop_rate_hz: 500
realtime_priority: 20             # SCHED_FIFO for the loop (0: normal scheduling; needs root or CAP_SYS_NICE)
lock_memory: true                 # mlockall: no page fault stalls the loop (needs root or CAP_IPC_LOCK)
cpu: 1                            # pin the loop's thread to this CPU (-1: any)
# Message authentication (docs/security.md): key_file "" takes --key-file, else $VINE_KEY_FILE
# (vine-launch sets it from the launch file); a path is relative to this file; none: no key.
bus: {key_file: "", freshness_window_ms: 500}
state_rate_hz: 100                # VINE_PRESSURE_STATE
watchdog:
  hold_after_ms: 250              # no valid command: hold the last set-points
  vent_after_ms: 1000             # then vent the sPAMs and stop growth
sensor_timeout_ms: 50             # no reading: fault, vent the sPAMs
overpressure_margin_kpa: 1.0      # a reading above limit + margin vents that valve
main_tube_safe_kpa: 5.0           # main tube after the vent timeout (below eversion at 6.9)
# PI per valve; an integral opposing an error above integral_reset_kpa is dropped (windup)
spam_gains: {kp_per_kpa: 0.4, ki_per_kpa_s: 0.8, integral_reset_kpa: 0.1}
main_tube_gains: {kp_per_kpa: 0.4, ki_per_kpa_s: 0.8, integral_reset_kpa: 0.1}
