# The tip camera with its intrinsics read from ViSP's XML camera file (vpXmlParserCamera).
visp_xml: tip_fisheye_170.xml
visp_camera_name: tip_fisheye_170
fov_deg: 170
rate_hz: 30
exposure: 1.0
