# Scenario A with thin obstacles (poles, masts) on the drones' likely
# paths: avoided, never covered.
name: scenario-a-obstacles
area: {size_x_m: 240, size_y_m: 240}
objects:
  - id: block-1
    box: {center_m: [60, -40], size_m: [20, 12], height_m: 18, yaw_deg: 15}
  - id: block-2
    box: {center_m: [-70, 55], size_m: [30, 16], height_m: 26, yaw_deg: 0}
  - id: block-3
    box: {center_m: [-45, -80], size_m: [14, 14], height_m: 38, yaw_deg: 30}
  - id: block-4
    box: {center_m: [85, 70], size_m: [24, 10], height_m: 10, yaw_deg: -20}
obstacles:
  - id: mast-1
    box: {center_m: [0, 60], size_m: [3, 3], height_m: 30, yaw_deg: 0}
  - id: mast-2
    box: {center_m: [30, -20], size_m: [2, 2], height_m: 25, yaw_deg: 0}
  - id: pole-1
    box: {center_m: [-40, 10], size_m: [3, 3], height_m: 35, yaw_deg: 45}
