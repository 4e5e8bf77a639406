# swarm_polar: realtime stepping for a world started by hand. Given after an experiment's file
# (`--params-file config/aggregation.yaml --params-file config/realtime.yaml`), its world
# section wins: a `-p mode:=realtime` on the command line does not, since ROS 2 gives a params
# file's node section precedence over `-p`.
world:
  ros__parameters:
    mode: realtime
