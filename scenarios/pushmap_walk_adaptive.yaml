# The same base as pushmap_walk.yaml with the adaptive gait (step timing decided every tick, stepping
# on demand), the angular momentum task on, and the trunk's orientation among the weighted
# objectives (level 4, weight 3: the trunk may pitch against a push, a hip strategy): the
# adaptive gait's push maps of docs/wbc.md, "Push recovery".
description: "Push-map base: walking towards a hand target 3 m ahead (adaptive gait)"
duration: 15.0
simulation: physics
robot: ../models/hrp2like/hrp2like.xml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0, position: [3.0, -0.3, 0.8]}
controller:
  gait: adaptive
  tasks:
    angular_momentum: {enabled: true}
    torso_orientation: {level: 4, weight: 3}
