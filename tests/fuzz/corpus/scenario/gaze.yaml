# Reach while looking at a moving point: the right hand walks to its target (the paper's `hand`
# task) while the head follows a point circling in a vertical plane ahead of the robot
# (a site_orientation task with look_at, next to the torso orientation on level 3). The neck
# turns the head; the roll about the line of sight is left free. docs/scenarios.md.
description: reach a target while the head looks at a moving point
duration: 12.0
simulation: physics
robot: ../models/hrp2like/hrp2like.xml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0, position: [0.80, -0.30, 0.80]}
    - {t: 6.0, position: [0.95, -0.15, 0.85]}
controller:
  tasks:
    gaze:
      type: site_orientation
      site: head
      level: 3
      look_at:
        circle: {center: [2.0, 0.0, 1.2], radius: 0.4, period: 5.0, normal: [1, 0, 0]}
      axis: [1, 0, 0]
      kp: 30
