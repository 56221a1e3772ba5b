# The paper's Test 2 (scenarios/reach_push.yaml) scaled to the icublike robot (models/icublike):
# target x, y x 0.7186 (leg length 0.5066 / 0.705 m), height 0.608 m (0.80 m is 0.380 m below
# HRP-2's shoulder; x 0.5983, the arm length ratio, below this robot's),
# pushes 15 N*s x 33.00 / 58 kg = 8.53 N*s.
# Run by the default controller; the paper's is the same file with `controller: {gait: fixed}`
# (docs/robot.md, "Shipped robots").
description: "Test 2 scaled to icublike: 8.53 N*s pushes"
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
pushes:
  - {t: 2.5, impulse: [0.0, 8.53, 0.0], site: torso}    # from the right
  - {t: 7.0, impulse: [-8.53, 0.0, 0.0], site: torso}   # from the front
