# A small gripper for berries and grapes (15-25 mm, a few grams). All numbers are design choices
# scaled from the paper template; lengths mm, pressures kPa, masses g.
name: berry_small
palm:
  outer_diameter: 22.0
  wall_thickness: 0.8
  dome_rise: 6.5
  chamber_height: 9.0
  rim_thickness: 0.45
  material: dragon_skin_30
joint:
  thickness: 1.5
  length: 2.5
fingers:
  count: 3
  length: 20.0
  width: 6.0
  root_thickness: 2.0
  tip_thickness: 0.8
  curl_deg: 80
  material: smooth_sil_960
cap:
  thickness: 2.5
  port_diameter: 3.0
  material: smooth_sil_960
  ring: {holes: 6, hole_diameter: 1.6, thickness: 0.8, material: pla}
scene:
  vacuum_kPa: -15
  objects:
    - {name: grape_18, shape: sphere, size: 18, mass_g: 4, friction: 0.5}
    - {name: blueberry_12, shape: sphere, size: 12, mass_g: 1.5, friction: 0.5}
analysis:
  tolerance: 0.05          # the shell level's measured model-form error is 0.036 (docs/bench): 0.05 is
                           # the tightest tolerance a reduced level meets; 0.01 would answer "not met"
