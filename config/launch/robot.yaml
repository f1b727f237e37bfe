# The paper's robot (Sec. II-B/II-C): the valve board on its serial link, the BNO055 on its
# UART, the tip camera through its V4L2 capture device, the tracker and the servo; every
# channel but the camera frames logged. Run from the repository root:
#   vine-launch config/launch/robot.yaml
# after the first power-up checks of docs/bringup.md (vine hardware check, vine camera
# calibrate, vine imu align). Device names are the udev links of docs/bringup.md. On a robot
# the processes may instead run as systemd units (docs/bringup.md, "systemd"), which
# supervise vine-valves with systemd's watchdog; use one or the other, not both.
# Growth is the operator's: `vine op grow --rate RATE` (docs/system.md).
lcm_url: udpm://239.255.76.67:7667?ttl=0
log: {enabled: true, directory: runs, channels: "VINE_([^C]|C[^A]).*"}
stop_timeout_s: 3
processes:
  - name: valves                 # the safety process: restarted at once, whatever its exit
    command: [vine-valves, --config, config/robot/valves.yaml]
    restart: always
    max_restarts: 1000
    restart_delay_s: 0.1          # at once, but a board that is gone does not spin the launcher
  - name: imu
    command: [vine-imu, --config, config/robot/imu.yaml]
    restart: on-failure
  - name: tracker
    command: [vine-tracker, --camera, config/robot/camera.yaml, --source, "v4l2:/dev/vine-camera",
              --tracker, dot, --rate, "200", --realtime-priority, "10"]
    restart: on-failure
  - name: servo
    command: [vine-servo, --robot, config/robot.yaml, --config, config/servo.yaml,
              --camera, config/robot/camera.yaml, --realtime-priority, "10"]
    restart: on-failure
