# One 5 cm box on the table and one place to put it.
name: pick_and_place
settings:
  time_step: 0.01        # 10 ms hydroelastic + lagged: the CI setting (see shared Drake notes)
  tick: 0.01
  contact_model: hydroelastic_with_fallback
  discrete_contact_approximation: lagged
objects:
  - name: box
    size: 0.05
    mass: 0.2
    position: [0.55, -0.20, 0.025]
    yaw: 0.0
places:
  target:
    position: [0.45, 0.30, 0.0]
    yaw: 0.0
