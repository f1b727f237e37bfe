# The closed-loop demo as separate processes over LCM (`vine demo` runs it in a private
# network namespace of its own; by hand, run vine-launch inside one: docs/system.md). Growth is
# held until the servo's start-up calibration is done, then the scenario's operator grows the
# robot toward the light. The tracker steps on each frame, the servo on each feature.
lcm_url: udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608   # camera frames need a large receive buffer
# Every channel but the camera frames (9 MB/s); channels: ".*" (or --log-channels '.*') keeps them.
log: {enabled: true, directory: runs, channels: "VINE_([^C]|C[^A]).*"}
stop_timeout_s: 3
key_file: runs/bus.key            # every process's bus key ($VINE_KEY_FILE; made 0600 if missing; docs/security.md)
processes:
  - name: sim
    # The simulator stands for the world, which keeps time whatever else the computer runs:
    # real-time priority, as the tracker's and the servo's (docs/system.md).
    command: [vine-sim, --scenario, config/scenarios/fig19_grow_to_light.yaml, --hold-growth-until-calibrated, --grey,
              --realtime-priority, "10"]
    restart: never
  - name: valves
    command: [vine-valves, --config, config/valves.yaml]
  - name: imu
    command: [vine-imu, --config, config/imu.yaml]
  - name: tracker
    command: [vine-tracker, --camera, config/cameras/tip_fisheye_170.yaml, --realtime-priority, "10"]
  - name: servo
    command: [vine-servo, --robot, config/robot.yaml, --config, config/servo.yaml, --camera, config/cameras/tip_fisheye_170.yaml,
              --realtime-priority, "10"]
  # The live Foxglove view (docs/python.md): ws://127.0.0.1:8765. Off by default;
  # vine-launch config/launch/demo.yaml --enable foxglove starts it.
  - name: foxglove
    command: [vine-foxglove-bridge, --robot, config/robot.yaml]
    enabled: false
