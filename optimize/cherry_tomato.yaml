# A gentle gripper for cherry tomatoes (up to 30 mm, about 7 g): the palm must snap shut at a light
# touch (a low trigger force, so the fruit is not pushed away or bruised) yet stay reliably open
# (a bistability margin, and an energy barrier: the work that snaps the open palm shut must exceed
# what a jolt of the arm on its way to the fruit gives it, of the order of the kinetic energy of the
# three open fingers, about 1.4 g of silicone, at 0.2 m/s: 0.03 mJ), and open with as little force
# as possible. Base: the paper's 31 mm gripper. Lengths mm, forces N, energies mJ. Verified at the
# shell level (the default). The palm may grow past the paper's 31 mm (its 28 mm fingers still close
# up to about 35.6 mm, a spec rule): at the shell no 31 mm palm with a rim of at least limits.min_wall
# (0.7 mm) reaches the margin or the barrier (on a grid of wall 0.7-1.4 mm, rise 7-10 mm at 16
# elements the best margin is 0.11 and the best barrier 0.019 mJ; a rim of 0.8 mm is monostable),
# while the margin grows with the diameter.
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
