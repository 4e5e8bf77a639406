# swarm_polar: dispersion (not in the paper; the behaviour ROS2swarm ships): 20 robots start
# crowded in a 5 m square and move apart until every robot's nearest neighbour is 2 m away.
# Read by the world, the metrics node, every robot (the /** section) and swarm-polar sim.
# Parameter reference: docs/PARAMETERS.md
/**:
  ros__parameters:
    behaviour: dispersion
    robots: 20
    seed: 0
    iterations: 500
    t_s: 0.22
    workspace: 5.0
    sensing_radius: 4.0
    dispersion_distance: 2.0
world:
  ros__parameters:
    mode: lockstep
    deadline: 5.0
