# A gentle gripper for cherry tomatoes (up to 30 mm, about 7 g): the palm must snap shut at a light
# touch (a low trigger force, so the fruit is not pushed away or bruised) yet stay reliably open
# (a bistability margin, and an energy barrier: the work that snaps the open palm shut must exceed
# what a jolt of the arm on its way to the fruit gives it, of the order of the kinetic energy of the
# three open fingers, about 1.4 g of silicone, at 0.2 m/s: 0.03 mJ), and open with as little force
# as possible. Base: the paper's 31 mm gripper. Lengths mm, forces N, energies mJ.
base: ../templates/gsg_paper.yaml
variables:
  palm.wall_thickness: [0.7, 1.6]
  palm.dome_rise: [6.0, 10.0]
  palm.rim_thickness: [0.6, 1.5]
  palm.outer_diameter: [31.0, 36.0]
targets:
  trigger_force_N: {min: 0.02, max: 0.05}
  bistability_margin: {min: 0.15}
  energy_barrier_mJ: {min: 0.03}
objective: {minimize: opening_force_N}
limits: {min_wall: 0.7}
# with the barrier the box holds two local optima, a shallow dome and a deep one (opening force
# 0.1245 and 0.1273 N at the verification): the GP start of 16 samples lands by the shallow one
solver: {gp_samples: 16}
