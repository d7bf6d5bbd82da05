# Golden figures: edem-pipe golden check compares, edem-pipe golden update rewrites the
# values (tolerances and reasons are kept). See README.md, "Golden files".
pipeline: paper
experiment: rupture experiments, sections 6 and 7
figures:
- stage: fault
  figure: outputs_sha256
  value: 1b6b554494be368c52708322074ae244395d845edf3375ebb9ff1fae7bfd5b39
  unit: ''
  reason: 'exact: bit-identical on 1 and 2 threads (tests); the same for every seed'
- stage: fault-bonds
  figure: outputs_sha256
  value: 2008991d88bbbf5d8146cfa5d14a57a053f5a8f79706bebaa4cb1688a54ea6f3
  unit: ''
  reason: 'exact: bit-identical on 1 and 2 threads (tests); the same for every seed'
- stage: printed-fault
  figure: outputs_sha256
  value: 93bf4b195c6d14ff2bec659c7b522d1da2ec573a9a5c33e0132f706557edf1a0
  unit: ''
  reason: 'exact: bit-identical on 1 and 2 threads (tests); the same for every seed'
- stage: printed-bonds
  figure: outputs_sha256
  value: a9e0fe9215427219bc39ef8346fc3bcabb6aecb134198e8e987c726b6153d4de
  unit: ''
  reason: 'exact: bit-identical on 1 and 2 threads (tests); the same for every seed'
- stage: fault-critical
  figure: beta_cr
  value: 1.0427600000000001
  unit: '1'
  relative: 0.000023
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (1.6e-05)
- stage: compressive-critical
  figure: cohesion_cr_n
  value: 591366950.4492353
  unit: N
  relative: 0.00067
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (2.642e+05)
- stage: standard
  figure: rupture_velocity_m_per_s
  value: 2631.5789206177174
  unit: m/s
  relative: 0.00528
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (9.268)
- stage: standard
  figure: vr_over_vp
  value: 0.862812760858268
  unit: '1'
  relative: 0.00528
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.003039)
- stage: standard
  figure: tension_cracks
  value: 583.0
  unit: '1'
  absolute: 4.5
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (3)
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
- stage: barrier[scale=beta,factor=1.1]
  figure: vr_over_vp
  value: 0.34879672318670973
  unit: '1'
  relative: 0.00636
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.001478)
- stage: barrier[scale=beta,factor=1.1]
  figure: arrested
  value: no
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier[scale=beta,factor=1.2]
  figure: arrested
  value: yes
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier[scale=beta,factor=1.2]
  figure: arrest_x_m
  value: 746.6537434973179
  unit: m
  relative: 3.12e-6
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.001555)
- stage: barrier[scale=beta,factor=1.3]
  figure: arrested
  value: yes
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier[scale=beta,factor=1.3]
  figure: arrest_x_m
  value: 746.6537434973179
  unit: m
  relative: 3.12e-6
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.001555)
- stage: barrier-random[scale=beta]
  figure: arrested
  value: yes
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-random[scale=beta]
  figure: arrest_x_m
  value: 746.6537434973179
  unit: m
  relative: 0.0299
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (14.89) and dt 8e-5 (0.001555)
- stage: barrier[scale=strain,factor=1.1]
  figure: vr_over_vp
  value: 0.7932343075389368
  unit: '1'
  relative: 0.00962
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.005088)
- stage: barrier[scale=strain,factor=1.2]
  figure: vr_over_vp
  value: 0.7451565186316901
  unit: '1'
  relative: 0.0268
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.01331)
- stage: barrier[scale=strain,factor=1.3]
  figure: vr_over_vp
  value: 0.6830601236989465
  unit: '1'
  relative: 1e-6
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (1.267e-07)
- stage: barrier-random[scale=strain]
  figure: vr_over_vp
  value: 0.7235125664502863
  unit: '1'
  relative: 0.00805
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.00388) and dt 8e-5 (0.001194)
- stage: barrier-angle-130
  figure: vr_over_vp
  value: 0.8628127655031295
  unit: '1'
  relative: 0.00529
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.003041)
- stage: printed-standard
  figure: vr_over_vp
  value: 1.19952333063951
  unit: '1'
  relative: 1e-6
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0)
- stage: compressive-standard
  figure: vr_over_vp
  value: 1.053482053674027
  unit: '1'
  relative: 0.00107
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.0007496)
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
  value: 4.0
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
  value: 306.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: fault-waves
  figure: p_compression_m_per_s
  value: 3033.2731205072864
  unit: m/s
  relative: 3.76e-6
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.007595)
- stage: fault-waves
  figure: p_tension_m_per_s
  value: 2144.840448887653
  unit: m/s
  relative: 1.72e-6
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.00246)
- stage: standard
  figure: vr_over_measured_p_compression
  value: 0.872404850215226
  unit: '1'
  relative: 0.00529
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.003058)
- stage: standard
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier[scale=beta,factor=1.1]
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier[scale=beta,factor=1.2]
  figure: outcome
  value: arrested
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier[scale=beta,factor=1.3]
  figure: outcome
  value: arrested
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-random[scale=beta]
  figure: outcome
  value: arrested
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier[scale=strain,factor=1.1]
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier[scale=strain,factor=1.2]
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier[scale=strain,factor=1.3]
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-random[scale=strain]
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-angle-130
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: printed-standard
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: compressive-standard
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-calibrated[factor=1.1]
  figure: vr_over_vp
  value: 0.7127585085852013
  unit: '1'
  relative: 0.0129
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.006145)
- stage: barrier-calibrated[factor=1.1]
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-calibrated[factor=1.2]
  figure: vr_over_vp
  value: 0.6305168968395604
  unit: '1'
  relative: 0.00765
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.003215)
- stage: barrier-calibrated[factor=1.2]
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-calibrated[factor=1.3]
  figure: vr_over_vp
  value: 0.5896969072800398
  unit: '1'
  relative: 0.00359
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.001412)
- stage: barrier-calibrated[factor=1.3]
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: barrier-random-calibrated
  figure: vr_over_vp
  value: 0.6088700117355882
  unit: '1'
  relative: 0.0479
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0.01946) and dt 8e-5 (0.0005412)
- stage: barrier-random-calibrated
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: compressive-calibrated-standard
  figure: vr_over_vp
  value: 1.0002318969722237
  unit: '1'
  relative: 0.000571
  reason: 1.5 x the largest deviation seen over seeds 7, 42 (0) and dt 8e-5 (0.0003805)
- stage: compressive-calibrated-standard
  figure: tension_cracks
  value: 10.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: compressive-calibrated-standard
  figure: shear_cracks
  value: 285.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: compressive-calibrated-standard
  figure: outcome
  value: reached_end
  unit: ''
  reason: 'exact: the same in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)'
- stage: crack-swarm-calibrated
  figure: cracks
  value: 2.0
  unit: '1'
  absolute: 0.5
  reason: identical in all four runs (seeds 1998, 7, 42; dt 1e-4, 8e-5)
- stage: second-crack-calibrated
  figure: threshold_offset_elements
  value: 9.0
  unit: elements
  absolute: 0.5
  reason: 'identical at seeds 1998, 7, 42; at dt 8e-5 the overlap guard stops the stage (50.9% of a radius at t = 2.64 s, README "Calibration"), so no dt deviation is measured'
