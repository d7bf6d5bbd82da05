# Golden figures: edem-pipe golden check compares, edem-pipe golden update rewrites the
# values (tolerances and reasons are kept). See README.md, "Golden files".
pipeline: paper
experiment: rupture experiments, sections 6 and 7
figures:
- stage: fault
  figure: outputs_sha256
  value: 5a6b58b71fb424f9fe13fb414bc650eb9dec9d28a74f7593ae99aaf848daa408
  unit: ''
  reason: 'exact: bit-identical on 1 and 2 threads (tests); the same for every seed'
- stage: fault-bonds
  figure: outputs_sha256
  value: fc4fdf0ebbe98a5d57a6d07983f2760e0a832bd853cc2873a7b5f730686fd474
  unit: ''
  reason: 'exact: bit-identical on 1 and 2 threads (tests); the same for every seed'
- stage: printed-fault
  figure: outputs_sha256
  value: 1e188608548146e014803bfc40ce0afb9965c0d105b8c0d47a18de5e1774a25e
  unit: ''
  reason: 'exact: bit-identical on 1 and 2 threads (tests); the same for every seed'
- stage: printed-bonds
  figure: outputs_sha256
  value: 2c7f355a8ce81e95db0ab7dd183cd7601f585c0944a8c230ef5f9ece44c3c22c
  unit: ''
  reason: 'exact: bit-identical on 1 and 2 threads (tests); the same for every seed'
- stage: fault-critical
  figure: beta_cr
  value: 1.04267
  unit: '1'
  relative: 8.63e-6
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (6e-06)
- stage: compressive-critical
  figure: cohesion_cr_n
  value: 586107746.7060772
  unit: N
  relative: 0.00067
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (2.618e+05)
- stage: standard
  figure: rupture_velocity_m_per_s
  value: 2830.300877320122
  unit: m/s
  relative: 0.00562
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (10.61)
- stage: standard
  figure: vr_over_vp
  value: 0.9279675007606957
  unit: '1'
  relative: 0.00562
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.003478)
- stage: standard
  figure: tension_cracks
  value: 583.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: standard
  figure: shear_cracks
  value: 0.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: standard
  figure: reached_end
  value: yes
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-110
  figure: vr_over_vp
  value: 0.33456008583745495
  unit: '1'
  relative: 0.0179
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.003986)
- stage: barrier-110
  figure: arrested
  value: yes
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-120
  figure: arrested
  value: yes
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-120
  figure: arrest_x_m
  value: 746.6263613360147
  unit: m
  relative: 2.75e-6
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.001367)
- stage: barrier-130
  figure: arrested
  value: yes
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-130
  figure: arrest_x_m
  value: 746.6263613360147
  unit: m
  relative: 2.75e-6
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.001367)
- stage: barrier-random
  figure: arrested
  value: yes
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-random
  figure: arrest_x_m
  value: 746.6263613360147
  unit: m
  relative: 0.03
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (14.91) and dt 8e-5 (0.001367)
- stage: barrier-strain-110
  figure: vr_over_vp
  value: 0.8628130591167298
  unit: '1'
  relative: 0.0156
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.008988)
- stage: barrier-strain-120
  figure: vr_over_vp
  value: 0.7969395800636893
  unit: '1'
  relative: 0.0166
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.008794)
- stage: barrier-strain-130
  figure: vr_over_vp
  value: 0.745156724960999
  unit: '1'
  relative: 0.00898
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.004459)
- stage: barrier-strain-random
  figure: vr_over_vp
  value: 0.7809051462276865
  unit: '1'
  relative: 0.00359
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.001871) and dt 8e-5 (0.0008389)
- stage: barrier-angle-130
  figure: vr_over_vp
  value: 0.9280683394426197
  unit: '1'
  relative: 0.00546
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.003377)
- stage: printed-standard
  figure: vr_over_vp
  value: 1.2610341009932782
  unit: '1'
  relative: 1e-6
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: compressive-standard
  figure: vr_over_vp
  value: 1.041793852730061
  unit: '1'
  relative: 0.0035
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.00243)
- stage: compressive-standard
  figure: tension_cracks
  value: 8.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: compressive-standard
  figure: shear_cracks
  value: 287.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: second-crack
  figure: threshold_offset_elements
  value: 6.0
  unit: elements
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: crack-swarm
  figure: cracks
  value: 2.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: crack-swarm-weakened
  figure: cracks
  value: 216.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
