base: ../reach_push.yaml
name: child
description: "a scenario that starts from another"
simulation: ideal
