# An object that appears mid-mission (at 120 s) and a drone failure at
# 300 s: the mission must notice the new object and go on without drone 2.
name: appearing
area: {size_x_m: 240, size_y_m: 240}
objects:
  - id: block-1
    box: {center_m: [60, -40], size_m: [20, 12], height_m: 18, yaw_deg: 15}
  - id: block-2
    box: {center_m: [-70, 55], size_m: [30, 16], height_m: 26, yaw_deg: 0}
  - id: late-block
    box: {center_m: [-30, -70], size_m: [16, 12], height_m: 20, yaw_deg: 10}
    appears_at_s: 120
events:
  - {at_s: 300, drone_fails: 2}
