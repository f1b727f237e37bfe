# The tip camera (Sec. II-C): a 170 degree fisheye (AccFly-like), 640x480 at 30 Hz, modelled
# exactly as ViSP's vpCameraParameters::ProjWithKannalaBrandtDistortion:
#   theta = atan(|(x, y)|), r_d = theta + k1 theta^3 + k2 theta^5 + k3 theta^7 + k4 theta^9,
#   (u, v) = (u0 + px x r_d / r, v0 + py y r_d / r).
# px is chosen so that 85 deg off axis lies at the left and right image edges (320 px from
# the centre): 170 degrees across the width; the corners lie outside the image circle.
# Pixel centres are at integer (u, v) (ViSP), so the centre of 640 x 480 is (319.5, 239.5).
# The same camera as a ViSP XML file: tip_fisheye_170.xml (vpXmlParserCamera).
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
