# Hardware bring-up, first stage: the valve controller on the valve board and the tip IMU
# only (no camera, no servo), everything logged: config/launch/robot.yaml adds the tracker
# and the servo (docs/bringup.md).
lcm_url: udpm://239.255.76.67:7667?ttl=0
log: {enabled: true, directory: runs}   # lcm-logger writes runs/<run>/vine.lcmlog
stop_timeout_s: 3
key_file: runs/bus.key            # every process's bus key ($VINE_KEY_FILE; made 0600 if missing; docs/security.md)
processes:
  - name: valves
    command: [vine-valves, --config, config/robot/valves.yaml]
    restart: always
    max_restarts: 1000
    restart_delay_s: 0.1          # at once, but a board that is gone does not spin the launcher
  - name: imu
    command: [vine-imu, --config, config/robot/imu.yaml]
    restart: on-failure
