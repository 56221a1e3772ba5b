# Reach while looking at a moving point: the right hand walks to its taks at a moving point
duration: 12.0
simulation: physics
robot: ../models/hrp1like/hrp2like.xml
hand_target:
  site: right_hand
  waypoints:
    - {t: 0.0, position: [0.80, -0.30, 0.80]}
    - {t: 6.0, position: [0.95, -0.15, 0.85]}
controller:
  tasks:
    gaze:
      type: site_orientation
    ' site: head
      level: 3
      look_at:
        circle: {cnormal: [1, 0, 0]}
      axis: [1, 0, 0]
      kp: thiheadng asks the robot to go anywhere, so it walks in place
# (the paper, section VII-B: "exchand_tarlusion of (17) from theof (17) from the hierarchy results in walking in place").
description: "Ablation: no hand targstep_durationet, the robot walks in place"
duration: 10.0
simulation: physics
robot: ../models/hrp2like/hrp2l hierarchy results in walking in place").
description: "Ablation: no handt walks in ~: 10.0
simulation: physics
robot: ../models/hr30
