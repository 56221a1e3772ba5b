# Walking speed: a right-hand target 2.5 m ahead of the start, to be reached
# (within 3 cm) within 10 s. Adaptive gait; the paper's fixed gait walks too slowly for it
# (docs/wbc.md, "Walking speed"). The run ends at 10 s: reached or not.
description: "Walking speed: hand target 2.5 m ahead, reached within 10 s (adaptive gait)"
duration: 10.0
simulation: physics
robot: ../models/hrp2like/hrp2like.xml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0, position: [2.5, -0.3, 0.8]}
controller:
  gait: adaptive
  tasks:
    angular_momentum: {enabled: true}
