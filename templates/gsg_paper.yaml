# The GSG paper's gripper (Dong et al., "GSG: A Granary Soft Gripper ...", Section II).
# PAPER = stated in the paper; EST = our estimate (the paper gives few dimensions: read off its
# figures' proportions or chosen so the design is bistable); lengths mm, pressures kPa, masses g.
name: gsg_paper
palm:
  outer_diameter: 31.0      # PAPER: "the GSG's diameter (31mm)"
  wall_thickness: 1.0       # EST: thin-walled spherical shell
  dome_rise: 9.0            # EST: deep enough to be bistable (shell level: margin ~0.5)
  chamber_height: 12.0      # EST
  rim_thickness: 0.6        # EST: thin, so the rim can turn and swing the fingers (a stiff rim
                            # clamps the dome, and a clamped cap is never bistable: DESIGN.md §4);
                            # at 0.8 the reference level finds this palm monostable, at 0.6 its margin is 0.26
  material: dragon_skin_30  # PAPER: Dragon Skin 30 for the palm
joint:                      # PAPER: "a thick joint in the inner side of the palm and finger"
  thickness: 2.0            # EST
  length: 3.0               # EST
fingers:
  count: 3                  # PAPER: three fingers
  length: 28.0              # EST
  width: 8.0                # EST
  root_thickness: 2.5       # EST ("gradual thinner taper" is the paper's)
  tip_thickness: 1.0        # EST
  curl_deg: 80              # EST: curved so the tips meet when closed (PAPER: closed as molded)
  material: smooth_sil_960  # PAPER: Smooth-Sil 960 for fingers and cap
cap:
  thickness: 3.0            # EST
  port_diameter: 4.0        # EST
  material: smooth_sil_960  # PAPER
  ring:
    holes: 6                # PAPER: fibre-reinforced ring with six holes
    hole_diameter: 2.0      # EST
    thickness: 1.0          # EST
    material: pla           # EST: printed
mold:
  clearance: 0.2
  wall: 3.0
  key_diameter: 3.0
  sprue_diameter: 6.0
  vent_diameter: 1.0
  bed: [220, 220, 250]
scene:
  vacuum_kPa: -20           # EST: the paper gives no vacuum level
  objects:                  # PAPER (Section III): the two printed test objects
    - {name: sphere_30, shape: sphere, size: 30, mass_g: 14, friction: 0.6}
    - {name: cube_30, shape: cube, size: 30, mass_g: 27, friction: 0.6}
analysis:
  tolerance: 0.05          # the shell level's measured model-form error is 0.036 (docs/bench): 0.05 is
                           # the tightest tolerance a reduced level meets; 0.01 would answer "not met"
