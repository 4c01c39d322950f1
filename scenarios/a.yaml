# Scenario A (Sec. 5.1): 4 unevenly distributed building blocks of
# different sizes and heights in 240 m x 240 m around the ground station.
name: scenario-a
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
