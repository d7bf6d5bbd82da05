# Golden figures: edem-pipe golden check compares, edem-pipe golden update rewrites the
# values (tolerances and reasons are kept). See README.md, "Golden files".
pipeline: paper
experiment: crust fracture, sections 4 and 5
figures:
- stage: crust
  figure: outputs_sha256
  value: 8cb553e73b62d1afd08040b37073e53b456bff1f8f04bba220d0c5e5542dc8a3
  unit: ''
  reason: 'exact: bit-identical on 1 and 2 threads (tests); the default seed''s bytes; other seeds give other packings'
- stage: crust
  figure: mean_radius_m
  value: 3.326133117893453
  unit: m
  relative: 0.000949
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.002104) and dt 8e-5 (0)
- stage: crust
  figure: sd_radius_m
  value: 0.7331203483705565
  unit: m
  relative: 0.0197
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.009612) and dt 8e-5 (0)
- stage: crust
  figure: inner_elements
  value: 1800.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: compress
  figure: packing_fraction
  value: 0.8192878582372736
  unit: '1'
  relative: 0.000115
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (6.284e-05) and dt 8e-5 (3.109e-05)
- stage: compress
  figure: coordination_number
  value: 3.4633333333333334
  unit: '1'
  relative: 0.0452
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.1044) and dt 8e-5 (0.02444)
- stage: crust-bonds
  figure: pore_springs
  value: 4051.0
  unit: '1'
  absolute: 61.5
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (9) and dt 8e-5 (41)
- stage: shear-box
  figure: cracks
  value: 305.0
  unit: '1'
  absolute: 84.0
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (56) and dt 8e-5 (4)
- stage: shear-box
  figure: force_drops
  value: 9.0
  unit: '1'
  absolute: 3.0
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (2) and dt 8e-5 (0)
- stage: shear-box
  figure: area_min_m2
  value: 83090.89845653427
  unit: m^2
  relative: 0.000124
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (6.888) and dt 8e-5 (0.5558)
- stage: shear-box
  figure: crack_axis_deg
  value: -21.278000380542498
  unit: deg
  relative: 0.146
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (2.071) and dt 8e-5 (1.321)
- stage: shear-box
  figure: event_size_exponent
  value: 2.177299853582955
  unit: '1'
  relative: 0.283
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.4111) and dt 8e-5 (0.07557)
- stage: crust-critical
  figure: beta_cr
  value: 1.10858
  unit: '1'
  relative: 0.114
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.08432) and dt 8e-5 (0.02535)
- stage: fracture-by-beta
  figure: cracks
  value: 749.0
  unit: '1'
  absolute: 2361.0
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (1504) and dt 8e-5 (1574)
- stage: fracture-by-beta
  figure: base_shear_drop_fraction
  value: 0.24946463981474354
  unit: '1'
  relative: 1.37
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.2274) and dt 8e-5 (0.03504)
