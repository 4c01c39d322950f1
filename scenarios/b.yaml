# Scenario B (Sec. 5.1): 6 unevenly distributed building blocks, one of
# them L-shaped, in 240 m x 240 m around the ground station.
name: scenario-b
area: {size_x_m: 240, size_y_m: 240}
objects:
  - id: block-1
    box: {center_m: [60, -40], size_m: [20, 12], height_m: 18, yaw_deg: 15}
  - id: block-2
    footprint_m: [[-90, 40], [-60, 40], [-60, 55], [-75, 55], [-75, 75], [-90, 75]]
    height_m: 24
  - id: block-3
    box: {center_m: [-45, -80], size_m: [14, 14], height_m: 38, yaw_deg: 30}
  - id: block-4
    box: {center_m: [85, 70], size_m: [24, 10], height_m: 10, yaw_deg: -20}
  - id: block-5
    box: {center_m: [20, 85], size_m: [16, 22], height_m: 32, yaw_deg: 5}
  - id: block-6
    box: {center_m: [95, -90], size_m: [18, 18], height_m: 14, yaw_deg: 45}
