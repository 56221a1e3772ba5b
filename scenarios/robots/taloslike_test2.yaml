# The paper's Test 2 (scenarios/reach_push.yaml) scaled to the taloslike robot (models/taloslike):
# target x, y x 1.1518 (leg length 0.8120 / 0.705 m), height 0.854 m (0.80 m is 0.380 m below
# HRP-2's shoulder; x 1.1500, the arm length ratio, below this robot's),
# pushes 15 N*s x 95.01 / 58 kg = 24.57 N*s.
# Run by the default controller; the paper's is the same file with `controller: {gait: fixed}`
# (docs/robot.md, "Shipped robots").
description: "Test 2 scaled to taloslike: 24.57 N*s pushes"
duration: 15.0
simulation: physics
robot: ../../models/taloslike/robot.yaml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0,  position: [0.921, -0.346, 0.854]}
    - {t: 4.6,  position: [1.094, -0.346, 0.854]}   # further forward
    - {t: 6.25,  position: [1.094, -0.173, 0.854]}   # sideways (to the left)
    - {t: 8.0,  position: [1.382, 0.000, 0.854]}   # forward and sideways
pushes:
  - {t: 2.5, impulse: [0.0, 24.57, 0.0], site: torso}    # from the right
  - {t: 7.0, impulse: [-24.57, 0.0, 0.0], site: torso}   # from the front
