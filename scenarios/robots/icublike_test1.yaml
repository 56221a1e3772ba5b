# The paper's Test 1 (scenarios/reach.yaml) scaled to the icublike robot (models/icublike):
# target x, y x 0.7186 (leg length 0.5066 / 0.705 m), height 0.608 m (0.80 m is 0.380 m below
# HRP-2's shoulder; x 0.5983, the arm length ratio, below this robot's).
# Run by the default controller; the paper's is the same file with `controller: {gait: fixed}`
# (docs/robot.md, "Shipped robots").
description: "Test 1 scaled to icublike"
duration: 15.0
simulation: physics
robot: ../../models/icublike/robot.yaml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0,  position: [0.575, -0.216, 0.608]}
    - {t: 4.6,  position: [0.683, -0.216, 0.608]}   # further forward
    - {t: 6.25,  position: [0.683, -0.108, 0.608]}   # sideways (to the left)
    - {t: 8.0,  position: [0.862, 0.000, 0.608]}   # forward and sideways
