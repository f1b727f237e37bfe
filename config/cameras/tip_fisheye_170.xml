<?xml version="1.0"?>
<root>
  <!--This file stores intrinsic camera parameters used
   in the vpCameraParameters Class of ViSP available
   at https://visp.inria.fr/download/ .
   It can be read with the parse method of
   the vpXmlParserCamera class.-->
  <camera>
    <!--Name of the camera-->
    <name>tip_fisheye_170</name>
    <!--Size of the image on which camera calibration was performed-->
    <image_width>640</image_width>
    <image_height>480</image_height>
    <!--Intrinsic camera parameters computed for each projection model-->
    <model>
      <!--Projection model type-->
      <type>ProjWithKannalaBrandtDistortion</type>
      <!--Pixel ratio-->
      <px>213.06999999999999</px>
      <py>213.06999999999999</py>
      <!--Principal point-->
      <u0>319.5</u0>
      <v0>239.5</v0>
      <!--Distortion coefficients-->
      <k1>0.01</k1>
      <k2>-0.002</k2>
      <k3>0</k3>
      <k4>0</k4>
      <k5>0</k5>
    </model>
  </camera>
</root>
