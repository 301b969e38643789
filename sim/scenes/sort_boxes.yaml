# Three cubes (40, 50 and 60 mm) to sort into three named bins on the table.
name: sort_boxes
settings:
  time_step: 0.01
  tick: 0.01
  contact_model: hydroelastic_with_fallback
  discrete_contact_approximation: lagged
objects:
  - name: red
    size: 0.04
    mass: 0.1
    position: [0.50, -0.30, 0.02]
    yaw: 0.3
  - name: green
    size: 0.05
    mass: 0.2
    position: [0.60, -0.15, 0.025]
    yaw: 0.0
  - name: blue
    size: 0.06
    mass: 0.3
    position: [0.45, -0.05, 0.03]
    yaw: -0.4
places:
  bin_red:
    position: [0.40, 0.25, 0.0]
    yaw: 0.0
  bin_green:
    position: [0.55, 0.20, 0.0]
    yaw: 0.0
  bin_blue:
    position: [0.65, 0.35, 0.0]
    yaw: 0.0
