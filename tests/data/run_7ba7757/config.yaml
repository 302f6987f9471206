seed: 5
protocol:
  stages:
  - name: wall_follow
    seconds: 10
    strategy: wall_follow
    vision: true
    dead_sectors: []
    params: {}
  - name: explore
    seconds: 3
    strategy: explore
    vision: true
    dead_sectors: []
    params: {}
  - name: blind
    seconds: 1
    strategy: blind
    vision: false
    dead_sectors: []
    params: {}
  odometry:
    kind: ideal
    sigma_v: 0.0
    sigma_omega: 0.0
    scale_v: 1.0
    scale_omega: 1.0
    bias_v: 0.0
    bias_omega: 0.0
  checkpoint_every_s: 1
  weight_snapshot_every_s: 1
  progress_every_s: 30.0
  backend: numba
  camera_hz: 100.0
  record_scan: false
  loop: compiled
  depth_noise: auto
connectome:
  odometry:
    distance_per_spike: 0.003
  head_direction:
    n_cells: 360
    fine_steps: 8
  grid:
    spacings:
    - 0.25
    - 0.7
    - 1.0
    - 7.0
    n_side: 10
    bump_radius: 1.0
    turn_inhibition: 2.0
  sensory:
    fov_deg: 58.0
    band_edges:
    - 0.1
    - 0.35
    - 0.7
    - 1.5
    - 4.0
  border:
    n_directions: 36
    A: 0.25
    wmax: 1.0
    tau_pre: 0.0
    threshold: 0.5
    pc0_anchor: false
    vision_overrides_recall: true
  place:
    n_cells: 40
    pc0_fraction: 0.75
    pc1_fraction: 0.6
    threshold: 1.0
    layer_weights:
    - 0.0
    - 0.2
    - 0.2
    - 0.6
    border_recruit_in_pc1: true
    general_recruit_in_pc0: true
  goal:
    n_colours: 4
    A: 0.25
    wmax: 1.0
    tau_pre: 0.02
    threshold: 0.5
  step:
    n_directions: 8
    race_ticks: 40
    ramp_tau: 0.2
    ramp_gain: 3.0
    drive_gain: 2.0
    race_inhibit: 4.0
    hold_self: 0.7
    hold_drive: 0.5
    block_deg: 30.0
    block_weight: 10.0
  motor:
    n_fine: 36
    kv: 0.2
    komega: 1.0
    tau_readout: 0.05
    max_v: 0.3
    max_omega: 1.5
    lmc_window_deg: null
  anchoring:
    enabled: false
    heading: true
    position: true
    min_votes: 2
    span: 4
    flat: 0.004
    chord_max: 0.2
    range_max: 2.0
    tau_memory: 10.0
    memory_rate: 0.2
    memory_exclusion: 0
    boot_s: 3.0
    boot_gain: 20.0
    window: 6
    imbalance: 1.0
    correction_deg: 0.01
    fast_imbalance: 0.0
    fast_correction_deg: 0.05
    drift_levels: 60
    drift_step: 0.05
    drift_growth: 1.0
    drift_count: 50
    drift_correction_deg: 0.05
    position_min_votes: 3
    position_range: 1.0
    position_A: 0.02
    position_recall: 0.5
    position_window: 2
    position_imbalance: 1.0
    correction_m: 0.0005
