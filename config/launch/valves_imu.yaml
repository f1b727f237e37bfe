# Hardware bring-up: the valve controller and the IMU, everything logged.
lcm_url: udpm://239.255.76.67:7667?ttl=0
log: {enabled: true, directory: runs}   # lcm-logger writes runs/<run>/vine.lcmlog
stop_timeout_s: 3
key_file: runs/bus.key            # every process's bus key ($VINE_KEY_FILE; made 0600 if missing; docs/security.md)
processes:
  - name: valves
    command: [vine-valves, --config, config/valves.yaml]
    restart: on-failure          # never | on-failure | always
    max_restarts: 5
  - name: imu
    command: [vine-imu, --config, config/imu.yaml]
    restart: on-failure
