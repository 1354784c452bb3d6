parameters:
  eye_on_hand: true
  robot_effector_frame: tool0
transformation:
  qw: 1
  qx: 0
  qy: 0
  qz: 0
  x: 0.05
  y: 0
  z: 0.1
