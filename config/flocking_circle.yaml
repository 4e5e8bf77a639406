# swarm_polar: flocking_circle experiment (paper, section "Numerical results").
# Read by the world, the metrics node, every robot (the /** section) and swarm-polar sim.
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
world:
  ros__parameters:
    mode: lockstep
    deadline: 5.0
