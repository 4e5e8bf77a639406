# swarm_polar: aggregation with bodies (docs/ARCHITECTURE.md, "Bodies"): every robot a disc of radius
# 0.06 m, contacts resolved by the world, collision avoidance off (set avoidance: true to add
# the barrier certificate, core/avoidance.py).
# Why 0.06 m: the paper's robot has an 88.41 mm axle and 20.5 mm wheels but gives no body; a
# round differential-drive robot (the e-puck: 70 mm across a 53 mm axle) is about 1.3 times
# as wide as its axle, so 1.3 x 88.41 mm = 115 mm, rounded up to a 120 mm disc.
# Parameter reference: docs/PARAMETERS.md
/**:
  ros__parameters:
    behaviour: aggregation
    robots: 10
    seed: 0
    iterations: 2000
    t_s: 0.22
    workspace: 80.0
    sensing_radius: 20.0
    body_radius: 0.06
    avoidance: false
    safety_margin: 0.05
    avoidance_gain: 0.5
world:
  ros__parameters:
    mode: lockstep
    deadline: 5.0
