# A strong gripper for a 200 g weight: the stiffest palm that still snaps (a high trigger force
# holds the fingers shut on the load), with a margin against snapping back, an opening force a
# finger-tip push can still give, and a holding force of twice the weight (2 x 0.2 kg x 9.81 = 3.9 N)
# on the base scene's 50 mm ball, the weight's stand-in (the holding force is the axial pull the
# grasp balances, the object's own weight included). Five variables, four targets. Base: the 46 mm
# template. Lengths mm, forces N. Verified at the shell level (the default). The palm's diameter is a
# variable and its chamber height not: at the shell no 46 mm palm with walls of at least 1 mm reaches
# a margin of 0.2 (the best of 400 Latin-hypercube designs of the box with rims of 1.0-1.3 mm: 0.13,
# 16 elements), the margin grows with the diameter, and the chamber height barely moves the path.
base: ../templates/large_50.yaml
variables:
  palm.wall_thickness: [1.0, 2.5]
  palm.dome_rise: [9.0, 15.0]
  palm.rim_thickness: [0.8, 2.0]
  palm.outer_diameter: [46.0, 56.0]
  joint.thickness: [2.0, 4.0]
targets:
  trigger_force_N: {min: 0.15}
  bistability_margin: {min: 0.2}
  opening_force_N: {max: 1.5}
  holding_force_N.ball_50: {min: 3.9}
objective: {maximize: trigger_force_N}
limits: {min_wall: 1.0}
robust: {E_rel: 0.1}
