# The robot's tip camera. Until `vine camera calibrate --output config/robot/camera.yaml`
# (docs/bringup.md) replaces it, the nominal 170 degree fisheye of
# config/cameras/tip_fisheye_170.yaml. image_width/image_height are what the capture device
# must deliver: the V4L2 source refuses another size.
name: tip_fisheye_170
image_width: 640
image_height: 480
px: 213.07
py: 213.07
u0: 319.5
v0: 239.5
kb_coefficients: [0.01, -0.002, 0.0, 0.0, 0.0]
fov_deg: 170
rate_hz: 30
exposure: 1.0
