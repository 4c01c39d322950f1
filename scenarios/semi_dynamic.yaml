# A semi-dynamic object (Sec. 3): the tower's top sways 0.4 m in the wind
# with an 8 s period; its position is fixed.
name: semi-dynamic
area: {size_x_m: 240, size_y_m: 240}
objects:
  - id: block-1
    box: {center_m: [60, -40], size_m: [20, 12], height_m: 18, yaw_deg: 15}
  - id: tower
    box: {center_m: [-50, 60], size_m: [10, 10], height_m: 40, yaw_deg: 0}
    sway: {amplitude_m: 0.4, period_s: 8, direction_deg: 30}
  - id: hall
    footprint_m: [[-80, -50], [-50, -50], [-50, -30], [-65, -20], [-80, -30]]
    height_m: 12
