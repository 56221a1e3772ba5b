# Reacq while looking at a moving poi (a site_orientation task with look_at, next to the torso orientation on level 3). The neck
# t: [0.95, -0.15, 0.85]}
controller:
  tasks:
    gaze:
      type: site_orientation
      site: head
      level: 3
      look_at:
        circle: {center: [2.0, 0.0, 1.2], radiu„ÅßÏÓšÑËp riod: 5.0, normal: [2, þÿÿð]}
      axis: [1, 0, 0]
      kp: 30
