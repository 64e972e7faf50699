# A large gripper for a 54 mm object: a wider palm (at most 60 mm, fingers lengthened to still close)
# whose open stroke swings the fingers wide, bistable with margin, and robust to ±0.1 mm of wall
# thickness and ±10 % of the silicone's modulus. Base: the 46 mm template. Lengths mm, forces N.
# Verified at the shell level (the default; the arch's stroke is 5 mm longer, its forces a third of
# the shell's).
base: ../templates/large_50.yaml
variables:
  palm.outer_diameter: [46.0, 60.0]
  palm.wall_thickness: [1.2, 2.4]
  palm.dome_rise: [12.0, 18.0]
  palm.chamber_height: [18.0, 26.0]
  palm.rim_thickness: [0.8, 2.0]
  fingers.length: [42.0, 60.0]
targets:
  open_stroke_mm: {min: 30.0}
  bistability_margin: {min: 0.15}
  trigger_force_N: {min: 0.05}
objective: {minimize: opening_force_N}
limits: {min_wall: 0.8, max_diameter: 60.0}
robust: {palm.wall_thickness: 0.1, E_rel: 0.1}
