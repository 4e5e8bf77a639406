# swarm_polar: flocking_circle with bodies (docs/ARCHITECTURE.md, "Bodies"): every robot a disc of radius
# 0.06 m, contacts resolved by the world, collision avoidance off (set avoidance: true to add
# the barrier certificate, core/avoidance.py).
# Why 0.06 m: the paper's robot has an 88.41 mm axle and 20.5 mm wheels but gives no body; a
# round differential-drive robot (the e-puck: 70 mm across a 53 mm axle) is about 1.3 times
# as wide as its axle, so 1.3 x 88.41 mm = 115 mm, rounded up to a 120 mm disc.
# Parameter reference: docs/PARAMETERS.md
/**:
  ros__parameters:
    behaviour: flocking
    robots: 5
    seed: 0
    iterations: 2000
    t_s: 0.22
    workspace: 80.0
    sensing_radius: .inf      # the platoon needs every follower to see its predecessor
    trajectory: circle
    trajectory_radius: 20.0
    trajectory_omega: 0.031415926535897934   # 2 pi / 200 rad/s
    spacing: 0.5
    body_radius: 0.06
    avoidance: false
    safety_margin: 0.05
    avoidance_gain: 0.5
world:
  ros__parameters:
    mode: lockstep
    deadline: 5.0
