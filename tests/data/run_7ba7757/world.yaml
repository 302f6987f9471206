name: double-T maze
robot: {radius: 0.1, height: 0.15, mass: 2.0, max_v: 0.3, max_omega: 1.5}
start: {x: 0.0, y: 0.35, heading: 1.5707963267948966}
walls:
- from: [-0.575, -0.025]
  to: [0.575, -0.025]
  thickness: 0.05
  height: 0.5
  name: stem_end
- from: [0.575, -0.025]
  to: [0.575, 1.9]
  thickness: 0.05
  height: 0.5
  name: stem_right
- from: [0.55, 1.875]
  to: [1.85, 1.875]
  thickness: 0.05
  height: 0.5
  name: bar_bottom_right
- from: [1.825, 1.9]
  to: [1.825, -0.025]
  thickness: 0.05
  height: 0.5
  name: right_inner_low
- from: [1.825, -0.025]
  to: [2.975, -0.025]
  thickness: 0.05
  height: 0.5
  name: yellow_end
- from: [2.975, -0.025]
  to: [2.975, 4.925]
  thickness: 0.05
  height: 0.5
  name: right_outer
- from: [2.975, 4.925]
  to: [1.825, 4.925]
  thickness: 0.05
  height: 0.5
  name: green_end
- from: [1.825, 4.925]
  to: [1.825, 3.0]
  thickness: 0.05
  height: 0.5
  name: right_inner_high
- from: [1.85, 3.025]
  to: [-1.85, 3.025]
  thickness: 0.05
  height: 0.5
  name: bar_top
- from: [-1.825, 3.0]
  to: [-1.825, 4.925]
  thickness: 0.05
  height: 0.5
  name: left_inner_high
- from: [-1.825, 4.925]
  to: [-2.975, 4.925]
  thickness: 0.05
  height: 0.5
  name: red_end
- from: [-2.975, 4.925]
  to: [-2.975, -0.025]
  thickness: 0.05
  height: 0.5
  name: left_outer
- from: [-2.975, -0.025]
  to: [-1.825, -0.025]
  thickness: 0.05
  height: 0.5
  name: blue_end
- from: [-1.825, -0.025]
  to: [-1.825, 1.9]
  thickness: 0.05
  height: 0.5
  name: left_inner_low
- from: [-1.85, 1.875]
  to: [-0.55, 1.875]
  thickness: 0.05
  height: 0.5
  name: bar_bottom_left
- from: [-0.575, 1.9]
  to: [-0.575, -0.025]
  thickness: 0.05
  height: 0.5
  name: stem_left
goals:
- colour: red
  wall: 10
  extent: [0.025, 1.125]
  side: left
  rgba: [0.85, 0.1, 0.1, 1.0]
- colour: green
  wall: 6
  extent: [0.025, 1.125]
  side: left
  rgba: [0.1, 0.7, 0.15, 1.0]
- colour: blue
  wall: 12
  extent: [0.025, 1.125]
  side: left
  rgba: [0.1, 0.25, 0.9, 1.0]
- colour: yellow
  wall: 4
  extent: [0.025, 1.125]
  side: left
  rgba: [0.95, 0.85, 0.1, 1.0]
