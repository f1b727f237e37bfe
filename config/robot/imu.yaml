# vine-imu on the robot: the BNO055 at the tip in UART mode (PS1 high), through a USB-UART
# adapter. R_CameraImu_rpy_deg is written by `vine imu align` (docs/bringup.md).
backend: bno055
serial: {device: /dev/vine-imu, baud: 115200}      # udev link (docs/bringup.md)
publish_rate_hz: 100
R_CameraImu_rpy_deg: [0, 0, 0]
