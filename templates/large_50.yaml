# A large four-finger gripper for 50 mm objects (the paper's speaker and maize cob class).
# All numbers are design choices scaled from the paper template; lengths mm, pressures kPa, masses g.
name: large_50
palm:
  outer_diameter: 46.0
  wall_thickness: 1.5
  dome_rise: 13.0
  chamber_height: 18.0
  rim_thickness: 0.9
  material: dragon_skin_30
joint:
  thickness: 2.8
  length: 4.0
fingers:
  count: 4
  length: 42.0
  width: 12.0
  root_thickness: 3.2
  tip_thickness: 1.4
  curl_deg: 80
  material: smooth_sil_960
cap:
  thickness: 3.5
  port_diameter: 5.0
  material: smooth_sil_960
  ring: {holes: 8, hole_diameter: 2.5, thickness: 1.2, material: pla}
scene:
  vacuum_kPa: -30
  objects:
    - {name: ball_50, shape: sphere, size: 50, mass_g: 60, friction: 0.6}
    - {name: cob_45, shape: cylinder, size: 45, length: 120, mass_g: 57, friction: 0.5}
analysis:
  tolerance: 0.05          # the shell level's measured model-form error is 0.036 (docs/bench): 0.05 is
                           # the tightest tolerance a reduced level meets; 0.01 would answer "not met"
