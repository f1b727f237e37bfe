# vine-imu: the tip IMU.
backend: sim                      # sim (VINE_SIM_IMU_RAW) | bno055
serial: {device: /dev/ttyUSB0, baud: 115200}   # BNO055 in UART mode (PS1 high)
bus: {key_file: "", freshness_window_ms: 500}   # as in valves.yaml (docs/security.md)
publish_rate_hz: 100              # VINE_IMU
R_CameraImu_rpy_deg: [0, 0, 0]    # IMU -> camera rotation (from `vine imu align`)
