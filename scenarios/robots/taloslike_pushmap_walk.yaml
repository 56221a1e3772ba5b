# Push-map base scaled to the taloslike robot (scenarios/pushmap_walk.yaml, the target 3 m ahead x 1.1518,
# the leg length ratio; the height as in taloslike_test1.yaml). Its impulses are scaled by the mass
# on the command line: `poise pushmap scenarios/robots/taloslike_pushmap_walk.yaml --magnitudes ...`
# (docs/robot.md, "Shipped robots"). The default controller; `controller: {gait: fixed}` added
# gives the paper's.
description: "Push-map base: taloslike walking towards a hand target 3.455 m ahead"
duration: 15.0
simulation: physics
robot: ../../models/taloslike/robot.yaml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0, position: [3.455, -0.346, 0.854]}
