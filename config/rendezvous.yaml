# swarm_polar: rendezvous experiment (paper, section "Numerical results").
# Read by the world, the metrics node, every robot (the /** section) and swarm-polar sim.
# Parameter reference: docs/PARAMETERS.md
/**:
  ros__parameters:
    behaviour: rendezvous
    robots: 10
    seed: 0
    iterations: 2000
    t_s: 0.22
    workspace: 80.0
    sensing_radius: 20.0
    zone_radius: 5.0
    d_lim: 20.0
world:
  ros__parameters:
    mode: lockstep
    deadline: 5.0
