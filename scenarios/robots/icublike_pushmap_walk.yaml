# Push-map base scaled to the icublike robot (scenarios/pushmap_walk.yaml, the target 3 m ahead x 0.7186,
# the leg length ratio; the height as in icublike_test1.yaml). Its impulses are scaled by the mass
# on the command line: `poise pushmap scenarios/robots/icublike_pushmap_walk.yaml --magnitudes ...`
# (docs/robot.md, "Shipped robots"). The default controller; `controller: {gait: fixed}` added
# gives the paper's.
description: "Push-map base: icublike walking towards a hand target 2.156 m ahead"
duration: 15.0
simulation: physics
robot: ../../models/icublike/robot.yaml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0, position: [2.156, -0.216, 0.608]}
