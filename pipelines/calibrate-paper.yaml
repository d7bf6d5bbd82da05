# Calibration of the readings the paper leaves open (README, "Calibration"): which settings,
# if any, reproduce its distinctive results, and how narrowly the results pin them.
#
#   cargo run --release -- run pipelines/calibrate-paper.yaml
#   then read results/calibrate-paper/<stage>/verdicts.md
#
# The stages up to the cases are pipelines/paper.yaml's, with the same parameters, so the two
# files share their objects in one cache. Every evaluation is an ordinary cached stage
# (results/calibrate-paper/<stage>-evaluations/point=K/stage=CASE): a repeated point costs
# nothing, and a killed calibration resumes where it stopped.
pipeline: calibrate-paper
seed: 1998

defaults:
  dt: 1.0e-4
  integrator: verlet

materials:
  fault-rock:
    preset: paper-table-6-1
    c_en: 2.0e6

stages:
  # --- pipelines/paper.yaml's fault model, prepared as there --------------------------------
  fault:
    kind: lattice
    material: fault-rock
    rows: 5
    columns: 300
    radius: 2.5
  fault-bonds:
    kind: bond
    needs: fault
  fault-press:
    kind: press
    needs: fault-bonds
    displacement: -0.1
    rate: 0.5
    end_columns: follow
  fault-preshear:
    kind: preshear
    needs: fault-press
    displacement: -4.0
    rate: 5.0
    end_columns: follow
  fault-critical:
    kind: critical
    needs: fault-preshear
    apply: [beta]
    cohesion_otherwise: 5.0e9
  fault-wide:
    kind: lattice
    material: fault-rock
    rows: 60
    columns: 100
    radius: 2.5
    support_bottom: false
    support_top: false
    support_end_columns: false
  fault-wide-bonds:
    kind: bond
    needs: fault-wide
  fault-waves-wide:
    kind: wave-speed
    needs: fault-wide-bonds
    supports: free
    source: 50.0
    stations: [25.0, 50.0, 75.0, 100.0, 125.0, 150.0]

  # --- Section 6.3.2: the barrier cases, as paper.yaml's `barrier` expansions ---------------
  barrier-110:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: &corner {x: 0.0, z: 0.0, count: 3}
    limits: &limits {duration: 1.5, quiet_time: 0.1}
    barrier: {start: 750.0, factor: 1.1, scale: [cohesion, strain]}
  barrier-120:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: {start: 750.0, factor: 1.2, scale: [cohesion, strain]}
  barrier-130:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: {start: 750.0, factor: 1.3, scale: [cohesion, strain]}
  barrier-random:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: {start: 750.0, random: [1.0, 1.5], scale: [cohesion, strain]}

  # Section 6: which mapping of the printed percentages to the model's strength gives the
  # paper's sequence? `gain` maps a printed ratio s to 1 + gain*(s - 1); the reading says
  # what it scales (beta itself, or the strain to failure beta - 1; beta' = s*beta is the
  # strain reading with gain beta/(beta - 1), about 21, so the two readings overlap); the
  # margin says how near its critical beta the model is handed on (6.2). Tolerances: the
  # paper's figures read to about +-0.03 Vp (92 m/s); "arrested near the barrier" as within
  # 50 m past its start; "arrested inside" the random barrier as at least 25 m into it. A
  # rupture that arrested has no speed: its speed target counts it 10 tolerances off
  # (`missing: 100`), farther than a rupture that runs through at a wrong speed within 920 m/s.
  calibrate-barriers:
    kind: calibrate
    cases: [barrier-110, barrier-120, barrier-130, barrier-random]
    free:
      gain: {range: [0.05, 8.0], log: true, set: [barrier.gain]}
      reading: {choices: {beta: [cohesion, beta], strain: [cohesion, strain]}, set: [barrier.scale]}
      margin: {range: [1.0, 1.15], set: ["fault-critical:margin"]}
    targets:
      - {case: barrier-110, figure: velocity_in_barrier_m_per_s, value: 2270.0, tolerance: 92.0, missing: 100.0, label: b110_velocity}
      - {case: barrier-120, figure: velocity_in_barrier_m_per_s, value: 1800.0, tolerance: 92.0, missing: 100.0, label: b120_velocity}
      - {case: barrier-130, figure: arrested, value: true, label: b130_arrested}
      - {case: barrier-130, figure: arrest_x_m, at_most: 800.0, tolerance: 25.0, label: b130_arrest_x}
      - {case: barrier-random, figure: arrested, value: true, label: random_arrested}
      - {case: barrier-random, figure: arrest_x_m, at_least: 775.0, tolerance: 25.0, label: random_arrest_x}
    design: 10
    starts: 2
    evaluations: 60

  # --- Section 7: the compressive model, as paper.yaml's ------------------------------------
  compressive-press:
    kind: press
    needs: fault-bonds
    displacement: 0.5
    rate: 0.5
    end_columns: follow
    lateral_strain: 0.02
  compressive-preshear:
    kind: preshear
    needs: compressive-press
    displacement: -4.0
    rate: 5.0
    end_columns: follow
  compressive-critical:
    kind: critical
    needs: compressive-preshear
    apply: [cohesion]
    beta_otherwise: 1.05
    margin: 1.3
  compressive-standard:
    kind: rupture
    needs: [compressive-critical, fault-waves-wide]
    incite: {x: 0.0, z: 0.0, count: 20}
    limits: *limits
  second-crack:
    kind: second-crack
    needs: compressive-critical
    first: {x: 750.0, z: 2.5, count: 1}
    settle_time: 0.1
    offsets: [100, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1]
    limits: *limits
  crack-swarm:
    kind: crack-swarm
    needs: compressive-critical
    z: 2.5
    pairs: [[100.0, 1395.0], [250.0, 1245.0], [400.0, 1095.0], [550.0, 945.0]]
    settle_time: 0.1
    trigger: [680.0, 820.0]
    limits: *limits
    watch: [300.0, 500.0, 700.0, 750.0, 900.0, 1100.0]

  # Section 7: how much the model is pressed (vertically and across), how far above its
  # critical C it is handed on, and how strongly its contacts are damped (c_en: Table 6.1
  # prints 2.0e7, paper.yaml uses 2.0e6; lower lets the front run freer). Targets: the compressive rupture at 2.2 km/s (0.72 Vp) with
  # shear cracks only (7.2); a first crack alone that does not spread, and a second one that
  # spreads from 9 elements away but not from 10 (7.3.1); a bilateral swarm (7.3.2). A threshold
  # counts in whole elements: tolerance 0.5 reproduces exactly 9.
  calibrate-compressive:
    kind: calibrate
    cases: [compressive-standard, second-crack, crack-swarm]
    free:
      press: {range: [0.2, 1.0], set: ["compressive-press:displacement"]}
      lateral_strain: {range: [0.0, 0.04], set: ["compressive-press:lateral_strain"]}
      margin: {range: [1.05, 1.6], set: ["compressive-critical:margin"]}
      c_en: {range: [2.0e4, 2.0e6], log: true, set: ["fault:material.c_en"]}
    targets:
      - {case: compressive-standard, figure: rupture_velocity_m_per_s, value: 2200.0, tolerance: 92.0, missing: 100.0, label: velocity}
      - {case: compressive-standard, figure: tension_cracks, at_most: 0.0, tolerance: 4.0, label: tension_cracks}
      - {case: second-crack, figure: first_crack_alone_propagated, value: false, label: first_crack_stays}
      - {case: second-crack, figure: threshold_offset_elements, value: 9.0, tolerance: 0.5, label: threshold}
      - {case: crack-swarm, figure: bilateral, value: true, label: swarm_bilateral}
    design: 16
    starts: 2
    evaluations: 48
