# A two-joint arm from URDF; the elbow follows the shoulder through a <mimic> tag:
# elbow = 0.25 rad - 0.5 shoulder.
name: two-link mimic
gravity: 9.81 m/s^2
urdf:
  file: two_link_mimic.urdf
