# The paper's Test 1 (scenarios/reach.yaml) scaled to the taloslike robot (models/taloslike):
# target x, y x 1.1518 (leg length 0.8120 / 0.705 m), height 0.854 m (0.80 m is 0.380 m below
# HRP-2's shoulder; x 1.1500, the arm length ratio, below this robot's).
# Run by the default controller; the paper's is the same file with `controller: {gait: fixed}`
# (docs/robot.md, "Shipped robots").
description: "Test 1 scaled to taloslike"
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
