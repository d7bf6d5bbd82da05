# Golden figures: edem-pipe golden check compares, edem-pipe golden update rewrites the
# values (tolerances and reasons are kept). See README.md, "Golden files".
pipeline: paper
experiment: crust fracture, sections 4 and 5
figures:
- stage: crust
  figure: outputs_sha256
  value: 963df5730d49d7b0c525dedcb556d5d7893fe6a878c4be9e3c67d0bff13777de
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
  value: 293.0
  unit: '1'
  absolute: 84.0
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (56) and dt 8e-5 (7)
- stage: shear-box
  figure: force_drops
  value: 10.0
  unit: '1'
  absolute: 7.5
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (5) and dt 8e-5 (2)
- stage: shear-box
  figure: area_min_m2
  value: 83090.90340593658
  unit: m^2
  relative: 0.000119
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (6.615) and dt 8e-5 (0.9064)
- stage: shear-box
  figure: crack_axis_deg
  value: -22.250027738402427
  unit: deg
  relative: 0.3
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (4.447) and dt 8e-5 (2.403)
- stage: shear-box
  figure: event_size_exponent
  value: 2.247019687497531
  unit: '1'
  relative: 0.201
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.3011) and dt 8e-5 (0.05128)
- stage: crust-critical
  figure: beta_cr
  value: 1.10874
  unit: '1'
  relative: 0.114
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.08452) and dt 8e-5 (0.02487)
- stage: fracture-by-beta
  figure: shear_cracks
  value: 0.0
  unit: '1'
  absolute: 0.5
  reason: 'identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5): lowering beta cracks by tension only; the crack count and the drop fraction are not pinned (golden/README.md)'
