# The worlds past 7 m, with the protocol sized to the world (stages ended from spikes,
# capped by the world's size: docs/experiment.md, *The sized protocol*), seeds 1-3, ideal
# and wheel odometry side by side (18 runs; see docs/results.md for the time it takes).
#   gridbot sweep worlds/suite_large.yaml --out sweeps/large
#   gridbot analyse table sweeps/large/world=*
protocol: sized
worlds:
  warehouse: warehouse.yaml    # the longest runs first
  shop_floor: shop_floor.yaml
  office: office.yaml
seeds: 1-3
axes:
  protocol.odometry:
    ideal: {kind: ideal}
    wheel: {kind: wheel}
