# The worlds suite (every world of worlds/ up to 7 m) with the protocol sized to the world
# (docs/experiment.md, *The sized protocol*): seeds 1-3, ideal and wheel odometry side by
# side (54 runs). The worlds past 7 m are in suite_large.yaml.
#   gridbot sweep worlds/suite_sized.yaml --out sweeps/suite_sized
#   gridbot analyse table sweeps/suite_sized/world=*
# heldout_l_room and heldout_ring are kept out of all tuning: report them apart.
protocol: sized
worlds:
  default: default
  plus: plus.yaml
  slam_arena: slam_arena.yaml
  hex_pillars: hex_pillars.yaml
  padded: padded.yaml
  rotated_room: rotated_room.yaml
  dead_ends: dead_ends.yaml
  heldout_l_room: heldout_l_room.yaml
  heldout_ring: heldout_ring.yaml
seeds: 1-3
axes:
  protocol.odometry:
    ideal: {kind: ideal}
    wheel: {kind: wheel}
