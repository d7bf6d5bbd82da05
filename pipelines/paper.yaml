# The paper's experiments as one pipeline: "Computer Simulations of Dynamic Fracture and
# Rupture Propagation". Sections 6-7 (rupture) and 4-5 (crust fracture) share nothing but the
# kernel, so they are independent branches of this graph.
#
#   cargo run --release -- run pipelines/paper.yaml
#   then read results/paper/summary.md (every case beside the paper's figures)
#
# Choices the paper leaves open are written here as parameters and explained in README.md,
# "Where we depart from the paper".
pipeline: paper
seed: 1998

defaults:
  dt: 1.0e-4            # s; the kernel refuses a dt above the stability bound (c_en = 2e6)
  integrator: verlet    # or paper (eq. 2.3.3-2.3.5)

materials:
  fault-rock:           # Table 6.1, density derived from Vp = 3.05 km/s (README), with
    preset: paper-table-6-1  # c_en = 2.0e6 N s/m: the printed 2.0e7 damps every contact
    c_en: 2.0e6              # five times over critically (README); see the printed-* stages
  fault-rock-printed:   # Table 6.1 exactly as printed (c_en = 2.0e7 N s/m)
    preset: paper-table-6-1
  fault-rock-compressive:  # the section-7 calibration's contact damping (README, "Calibration")
    preset: paper-table-6-1
    c_en: 1.580629e6
  crust-rock:           # Table 4.2.2
    preset: paper-table-4-2-2

stages:
  # Section 6.1: 1,500 discs of radius 2.5 m, 5 rows of 300 on a square lattice,
  # the top and bottom rows and the end columns supports (894 inner, 606 support).
  fault:
    kind: lattice
    material: fault-rock
    rows: 5
    columns: 300
    radius: 2.5

  # Section 2.4.1 on the fault model: pore springs within alpha*(ri + rj), alpha = 1.1
  # (none between two support elements).
  fault-bonds:
    kind: bond
    needs: fault

  # Section 6.2, preparation: the bottom support moved vertically at a constant rate (here
  # pulled down 0.1 m: the paper's pore springs end up "under tension", 7.2), then damped to
  # rest; the end columns follow the bottom support linearly in height (README).
  fault-press:
    kind: press
    needs: fault-bonds
    displacement: -0.1
    rate: 0.5
    end_columns: follow

  # ... then moved horizontally, to the left so that the bottom-left corner is the critical
  # place (6.3.1), by 4 m: enough for beta_cr ~ 1.04, near Table 6.1's 1.05. Table 6.1's
  # preparation strengths (beta 1.10, C 5e12 N) keep every pore spring intact.
  fault-preshear:
    kind: preshear
    needs: fault-press
    displacement: -4.0
    rate: 5.0
    end_columns: follow

  # Section 5.2 / 6.2: beta lowered over time until the first crack gives beta_cr; C is set to
  # Table 6.1's critical 5.0e9 N, which is far above the model's shear demand (the stage
  # reports it), so cracks come by tension, as the paper attributes its speed to.
  fault-critical:
    kind: critical
    needs: fault-preshear
    apply: [beta]
    cohesion_otherwise: 5.0e9

  # Wave speeds measured by a pulse (README, "Wave speeds"), not computed from the constants:
  # the lattice as a medium (every row bonded alike, its supports released; a plane P wave
  # then meets no ground) ...
  fault-medium-bonds:
    kind: bond
    needs: fault
    between_supports: true
  fault-waves:
    kind: wave-speed
    needs: fault-medium-bonds
    supports: free
  # ... and a wide block of the same lattice (60 rows, no supports), where a transverse step
  # is a plane S wave (in the five rows above it bends the strip): the speeds the ruptures
  # are compared with ...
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
  # ... and each prepared model as it is, at rest after pre-shear between its fixed rows:
  # the wave is guided there, and its earliest part is timed.
  fault-waves-prepared:
    kind: wave-speed
    needs: fault-preshear

  # Section 6.3.1: the standard case, a few pore springs broken at the bottom-left corner.
  standard:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: &corner {x: 0.0, z: 0.0, count: 3}
    limits: &limits {duration: 1.5, quiet_time: 0.1}

  # Section 6.3.2: barriers from the middle (x >= 750 m), one stage per reading and factor
  # (`edem-pipe show pipelines/paper.yaml barrier` lists them). Readings of "C_EDEM and
  # beta_cr" scaled, literally: `beta`, as written (beta' = s*beta); `strain`, the strain to
  # failure (beta' - 1 = s*(beta - 1)). The calibrated reading follows them.
  barrier:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: {start: 750.0}
    matrix:
      barrier.scale: &readings {beta: [cohesion, beta], strain: [cohesion, strain]}
      barrier.factor: [1.1, 1.2, 1.3]
  # The random 100-150% barrier in both readings: one random field (the expansions of a matrix
  # draw the same numbers), so the two readings are compared on the same barrier.
  barrier-random:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: {start: 750.0, random: [1.0, 1.5]}
    matrix:
      barrier.scale: *readings

  # The calibrated reading, the default one of the report (pipelines/calibrate-paper.yaml,
  # README "Calibration"): of the mappings of the printed percentages to the model's strength
  # searched there (beta or the strain to failure scaled, by 1 + gain*(s - 1), the model handed
  # on at margin*(beta_cr - 1)), the one nearest to the paper's 2.27 and 1.8 km/s: the strain
  # reading with gain 2.27, handed on at a margin of 1.04. No setting searched also arrests
  # the 130% and the random barrier: the calibration says so, and these stages show it.
  fault-critical-calibrated:
    kind: critical
    needs: fault-preshear
    apply: [beta]
    cohesion_otherwise: 5.0e9
    margin: 1.039435
  barrier-calibrated:
    kind: rupture
    needs: [fault-critical-calibrated, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: {start: 750.0, scale: [cohesion, strain], gain: 2.266555}
    matrix:
      barrier.factor: [1.1, 1.2, 1.3]
  barrier-random-calibrated:
    kind: rupture
    needs: [fault-critical-calibrated, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: {start: 750.0, random: [1.0, 1.5], scale: [cohesion, strain], gain: 2.266555}

  # The "cohesion and friction angle" reading (6.3.2.1): with tension cracks only, it cannot
  # slow the rupture; one factor shows it.
  barrier-angle-130:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: {start: 750.0, factor: 1.3, scale: [cohesion, friction_angle]}

  # The barrier family as one table (a row per stage, its reading and factor as columns):
  # results/paper/barriers/collected.parquet.
  barriers:
    kind: collect
    needs: [standard, barrier-calibrated, barrier-random-calibrated, barrier, barrier-random, barrier-angle-130]
    figures: [rupture_velocity_m_per_s, vr_over_vp, outcome, arrested, arrest_x_m, front_reach_m,
              tension_cracks, shear_cracks, steps, dt_fraction]

  # The same chain with Table 6.1's printed c_en = 2.0e7 N s/m (dt halved for its bound).
  printed-fault:
    kind: lattice
    material: fault-rock-printed
    rows: 5
    columns: 300
    radius: 2.5
  printed-bonds:
    kind: bond
    needs: printed-fault
  printed-press:
    kind: press
    needs: printed-bonds
    dt: 5.0e-5
    displacement: -0.1
    rate: 0.5
    end_columns: follow
  printed-preshear:
    kind: preshear
    needs: printed-press
    dt: 5.0e-5
    displacement: -4.0
    rate: 5.0
    end_columns: follow
  printed-critical:
    kind: critical
    needs: printed-preshear
    dt: 5.0e-5
    apply: [beta]
    cohesion_otherwise: 5.0e9
  printed-waves-prepared:
    kind: wave-speed
    needs: printed-preshear
    dt: 5.0e-5
  printed-standard:
    kind: rupture
    needs: [printed-critical, fault-waves-wide]
    dt: 5.0e-5
    incite: *corner
    limits: *limits

  # Section 7.2: the model altered so its pore springs carry compression: pressed up 0.5 m
  # and shortened 2% horizontally, then pre-sheared as before.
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

  # Cracks now come by shear, C + mu*f_pn: C lowered until the first crack gives C_cr; beta
  # is Table 6.1's critical 1.05. The model is handed on at 1.3 C_cr: nearer C_cr the whole
  # fault sits so close to its shear strength that one crack spreads by itself, which 7.3.1
  # rules out (README: margins 1.05-1.26 tried).
  compressive-critical:
    kind: critical
    needs: compressive-preshear
    apply: [cohesion]
    beta_otherwise: 1.05
    margin: 1.3

  # The standard rupture in the compressive model: 20 pore springs broken at the corner (3,
  # 6 and 10 do not start a rupture at this margin).
  compressive-waves-prepared:
    kind: wave-speed
    needs: compressive-preshear
  compressive-standard:
    kind: rupture
    needs: [compressive-critical, fault-waves-wide]
    incite: {x: 0.0, z: 0.0, count: 20}
    limits: *limits

  # Section 7.3.1: one crack at the bottom centre (C and mu set to zero there), damped to
  # rest; then a second crack 100, 10, 9, ... 1 elements to its left, each from that state.
  second-crack:
    kind: second-crack
    needs: compressive-critical
    first: {x: 750.0, z: 2.5, count: 1}
    settle_time: 0.1
    offsets: [100, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1]
    limits: *limits

  # Section 7.3.2: pairs of isolated cracks from both ends inwards, damped to rest after
  # each, eight in all; then the cohesion of two distant elements set to zero.
  crack-swarm:
    kind: crack-swarm
    needs: compressive-critical
    z: 2.5
    pairs: [[100.0, 1395.0], [250.0, 1245.0], [400.0, 1095.0], [550.0, 945.0]]
    settle_time: 0.1
    trigger: [680.0, 820.0]
    limits: *limits
    watch: &watch [300.0, 500.0, 700.0, 750.0, 900.0, 1100.0]

  # The same with the trigger next to the innermost cracks and its friction removed too.
  crack-swarm-weakened:
    kind: crack-swarm
    needs: compressive-critical
    z: 2.5
    pairs: [[100.0, 1395.0], [250.0, 1245.0], [400.0, 1095.0], [550.0, 945.0]]
    settle_time: 0.1
    trigger: [575.0, 920.0]
    trigger_friction: 0.0
    limits: *limits
    watch: *watch

  # Section 7 under the calibrated settings (pipelines/calibrate-paper.yaml's best point,
  # README "Calibration"): pressed up 0.44 m and shortened 3.3% across, handed on at 1.33 C_cr,
  # contacts damped by c_en = 1.58e6 N s/m. It reproduces the paper's second-crack threshold
  # (from 9 elements, not from 10 or 100); no setting searched also gives 2.2 km/s with shear
  # cracks only, or a bilateral swarm: the calibration says so, and these stages show it.
  compressive-calibrated-fault:
    kind: lattice
    material: fault-rock-compressive
    rows: 5
    columns: 300
    radius: 2.5
  compressive-calibrated-bonds:
    kind: bond
    needs: compressive-calibrated-fault
  compressive-calibrated-press:
    kind: press
    needs: compressive-calibrated-bonds
    displacement: 0.44232
    rate: 0.5
    end_columns: follow
    lateral_strain: 0.033256
  compressive-calibrated-preshear:
    kind: preshear
    needs: compressive-calibrated-press
    displacement: -4.0
    rate: 5.0
    end_columns: follow
  compressive-calibrated-critical:
    kind: critical
    needs: compressive-calibrated-preshear
    apply: [cohesion]
    beta_otherwise: 1.05
    margin: 1.33061
  compressive-calibrated-standard:
    kind: rupture
    needs: [compressive-calibrated-critical, fault-waves-wide]
    incite: {x: 0.0, z: 0.0, count: 20}
    limits: *limits
  second-crack-calibrated:
    kind: second-crack
    needs: compressive-calibrated-critical
    first: {x: 750.0, z: 2.5, count: 1}
    settle_time: 0.1
    offsets: [100, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1]
    limits: *limits
  crack-swarm-calibrated:
    kind: crack-swarm
    needs: compressive-calibrated-critical
    z: 2.5
    pairs: [[100.0, 1395.0], [250.0, 1245.0], [400.0, 1095.0], [550.0, 945.0]]
    settle_time: 0.1
    trigger: [680.0, 820.0]
    limits: *limits
    watch: *watch

  # Every case beside the paper's figures: results/paper/summary.md.
  report:
    kind: report
    needs: [standard, barrier-calibrated, barrier-random-calibrated, barrier, barrier-random, barrier-angle-130, printed-standard,
            compressive-calibrated-standard, second-crack-calibrated, crack-swarm-calibrated, compressive-standard, second-crack,
            crack-swarm, crack-swarm-weakened]
    title: "Rupture experiments of sections 6 and 7 beside the paper"
    cases:
      - {stage: standard, label: "standard (6.3.1)", paper_velocity: 2760, paper: "2.76 km/s, 0.90 Vp"}
      - {stage: "barrier-calibrated[factor=1.1]", label: "110% barrier, calibrated reading", paper_velocity: 2270, paper: "2.27 km/s"}
      - {stage: "barrier-calibrated[factor=1.2]", label: "120% barrier, calibrated reading", paper_velocity: 1800, paper: "1.8 km/s"}
      - {stage: "barrier-calibrated[factor=1.3]", label: "130% barrier, calibrated reading", paper: "arrested near the barrier"}
      - {stage: barrier-random-calibrated, label: "random 100-150% barrier, calibrated reading", paper: "zigzag, then arrested inside"}
      - {stage: "barrier[scale=beta,factor=1.1]", label: "110% barrier, beta as written", paper_velocity: 2270, paper: "2.27 km/s"}
      - {stage: "barrier[scale=beta,factor=1.2]", label: "120% barrier, beta as written", paper_velocity: 1800, paper: "1.8 km/s"}
      - {stage: "barrier[scale=beta,factor=1.3]", label: "130% barrier, beta as written", paper: "arrested near the barrier"}
      - {stage: "barrier-random[scale=beta]", label: "random 100-150% barrier, beta as written", paper: "zigzag, then arrested inside"}
      - {stage: "barrier[scale=strain,factor=1.1]", label: "110% barrier, strain to failure", paper_velocity: 2270, paper: "2.27 km/s"}
      - {stage: "barrier[scale=strain,factor=1.2]", label: "120% barrier, strain to failure", paper_velocity: 1800, paper: "1.8 km/s"}
      - {stage: "barrier[scale=strain,factor=1.3]", label: "130% barrier, strain to failure", paper: "arrested near the barrier"}
      - {stage: "barrier-random[scale=strain]", label: "random barrier, strain to failure", paper: "zigzag, then arrested inside"}
      - {stage: barrier-angle-130, label: "130% barrier, cohesion and friction angle", paper: "arrested near the barrier"}
      - {stage: printed-standard, label: "standard, printed c_en = 2.0e7", paper_velocity: 2760, paper: "2.76 km/s"}
      - {stage: compressive-calibrated-standard, label: "compressive pore springs (7.2), calibrated", paper_velocity: 2200, paper: "2.2 km/s, no tension cracks"}
      - {stage: second-crack-calibrated, label: "second crack (7.3.1), calibrated", paper: "propagates from 9 elements, not from 10 or 100"}
      - {stage: crack-swarm-calibrated, label: "isolated cracks, then trigger (7.3.2), calibrated", paper: "bilateral; reactions rise, then drop"}
      - {stage: compressive-standard, label: "compressive pore springs (7.2)", paper_velocity: 2200, paper: "2.2 km/s, no tension cracks"}
      - {stage: second-crack, label: "second crack (7.3.1)", paper: "propagates from 9 elements, not from 10 or 100"}
      - {stage: crack-swarm, label: "isolated cracks, then trigger (7.3.2)", paper: "bilateral; reactions rise, then drop"}
      - {stage: crack-swarm-weakened, label: "isolated cracks, trigger weakened near them", paper: "bilateral; reactions rise, then drop"}

  # Section 4.2, Table 4.2.1: 1,800 inner discs with log-normal radii (eq. 4.2.1) placed
  # without overlap, in a ring of 244 wall elements and an outer frame of 166 (README: the
  # radii are scaled so the count fits the 400 x 200 m box).
  crust:
    kind: packing
    material: crust-rock
    count: 1800
    width: 400
    height: 200

  # Section 4.2: pressed from all sides by conventional DEM (no pore springs) to 400 x 200 m,
  # the walls then put on restoring springs ("allowed to deflect") and damped to rest.
  compress:
    kind: compress
    needs: crust
    width: 400
    height: 200
    rate: 5.0
    wall_stiffness: 9.0e8
    wall_damping: 2.0e6

  # Section 4.2: pore springs set on the compressed assembly (Figure 4.2.4).
  crust-bonds:
    kind: bond
    needs: compress

  # Section 4.3: the box sheared with displacement control, the walls on their springs: the
  # side walls' anchors moved 40 m up (left) and down (right), the top and bottom walls'
  # linearly in between (README: the horizontal sense spreads the cracks over the box).
  shear-box:
    kind: shear-box
    needs: crust-bonds
    displacement: 80.0
    rate: 20.0
    direction: vertical
    stations: [1.0, 2.0, 3.0, 4.0]
    bin: 0.05
    event_window: 0.005

  # Section 5.2: the lower support displaced horizontally at a constant rate to 7.5 m, the
  # side walls following linearly in height (held, they tear 32 pore springs at the bottom
  # corners), beta held at 1.2 so that nothing breaks (at Table 4.2.2's 1.1 one spring does);
  # then damped to rest (Figures 5.2.3, 5.2.4).
  preshear-base:
    kind: preshear
    needs: crust-bonds
    driven: wall_bottom
    opposite: wall_top
    displacement: 7.5
    rate: 2.5
    end_columns: follow
    ends: [wall_left, wall_right]
    beta: 1.2

  # Section 5.2: beta lowered until the first crack (the shared critical stage kind).
  crust-critical:
    kind: critical
    needs: preshear-base
    apply: [beta]

  # Section 5.3: beta lowered gradually from beta_cr; the base reactions and the horizontal
  # displacement of elements on seven vertical lines (Figure 5.2.5).
  fracture-by-beta:
    kind: fracture-by-beta
    needs: crust-critical
    beta_rate: 0.04
    duration: 2.5
    lines: [25.0, 80.0, 140.0, 200.0, 260.0, 320.0, 375.0]
    line_height: 100.0
