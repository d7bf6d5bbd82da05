# What accuracy costs in time: the standard rupture of pipelines/paper.yaml and one barrier
# case (120%, beta scaled as written: it arrests at the barrier), swept over the time step, the
# integrator, the effects a user might drop, the energy ledger and the resolution.
#
#   cargo run --release -- run pipelines/accuracy.yaml --jobs 1
#   cargo run --release -- accuracy pipelines/accuracy.yaml
#   then read results/accuracy/accuracy.md and look at results/accuracy/accuracy.png
#
# (--jobs 1 so that each stage's wall time and peak memory are its own.) The preparation
# (lattice, bonds, press, pre-shear, critical) is the paper's, so a cache that ran
# pipelines/paper.yaml already holds it. A time step is a fraction of the stability bound of
# the model the stage loads (`dt_fraction`; `edem-pipe timestep` prints the bound): on the
# prepared fault it is 2.51e-4 s, so the paper's dt = 1e-4 s is 0.40 of it.
#
# Resolution: the same 1,500 x 25 m fault with element radius 2.5 m (1,500 elements, the
# paper's), 1.25 m (6,000) and 0.625 m (24,000). The rule that keeps the model's physics
# (README, "The accuracy study"): a 2D disc has mass rho*pi*r^2 and its springs sit 2r apart,
# so the wave speeds 2*sqrt(k/(pi*rho)) do not depend on r: every stiffness and the density
# stay; a dashpot's damping ratio c/(2*sqrt(k*m)) goes as c/r, so every c scales with r; beta
# is a strain and stays; C is a force per pore spring and there are 1/r of them per metre, so
# C scales with r (the strength per unit length stays); the incitation breaks the pore springs
# within the same area, so its count goes as 1/r^2 (3, 12, 48).
pipeline: accuracy
seed: 1998

defaults:
  dt: 1.0e-4
  integrator: verlet

materials:
  fault-rock:
    preset: paper-table-6-1
    c_en: 2.0e6
  fault-rock-r125:      # radius 1.25 m: c and C halved
    preset: paper-table-6-1
    c_en: 1.0e6
    c_es: 6.0e5
    C: 2.5e12
  fault-rock-r0625:     # radius 0.625 m: c and C quartered
    preset: paper-table-6-1
    c_en: 5.0e5
    c_es: 3.0e5
    C: 1.25e12

stages:
  # The paper's preparation, exactly as pipelines/paper.yaml writes it.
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

  # The time step, with the verlet integrator (the default) ...
  standard:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: &corner {x: 0.0, z: 0.0, count: 3}
    limits: &limits {duration: 1.5, quiet_time: 0.1}
    matrix: &steps
      dt_fraction: [0.05, 0.1, 0.2, 0.4, 0.8]
  barrier:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: &barrier {start: 750.0, factor: 1.2, scale: [cohesion, beta]}
    matrix: *steps
  # ... and with the paper's (2.3.3-2.3.5), which gains energy by sqrt(1 + (omega dt)^2/2) a
  # step: at 0.4 and 0.8 of the bound the energy guard stops it (16% and 93% over the ledger's
  # balance, more than the 10% margin), so it is swept to 0.2.
  standard-paper:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    integrator: paper
    matrix: &paper-steps
      dt_fraction: [0.05, 0.1, 0.2]
  barrier-paper:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: *barrier
    integrator: paper
    matrix: *paper-steps

  # The effects a user might drop, one at a time, and the energy ledger, at 0.4 of the bound.
  standard-effects:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    dt_fraction: 0.4
    matrix: &effects
      effects:
        rotation-off: {rotation: false}
        friction-off: {friction: false}
        contact-dashpots-off: {contact_dashpots: false}
        pore-dashpots-off: {pore_dashpots: false}
      # (the paper's fault has c_pn = c_ps = 0: the scene leaves its pore dashpots out anyway)
  barrier-effects:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: *barrier
    dt_fraction: 0.4
    matrix: *effects
  standard-ledger:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    dt_fraction: 0.4
    matrix: &ledger
      energy_ledger: [false]
  barrier-ledger:
    kind: rupture
    needs: [fault-critical, fault-waves-wide]
    incite: *corner
    limits: *limits
    barrier: *barrier
    dt_fraction: 0.4
    matrix: *ledger

  # Resolution 1.25 m: the same preparation on 10 rows of 600, every dynamic stage at 0.4 of
  # its bound (the paper's dt is 0.38-0.40 of it at 2.5 m).
  fault-r125:
    kind: lattice
    material: fault-rock-r125
    rows: 10
    columns: 600
    radius: 1.25
  fault-r125-bonds:
    kind: bond
    needs: fault-r125
  fault-r125-press:
    kind: press
    needs: fault-r125-bonds
    dt_fraction: 0.4
    displacement: -0.1
    rate: 0.5
    end_columns: follow
  fault-r125-preshear:
    kind: preshear
    needs: fault-r125-press
    dt_fraction: 0.4
    displacement: -4.0
    rate: 5.0
    end_columns: follow
  fault-r125-critical:
    kind: critical
    needs: fault-r125-preshear
    dt_fraction: 0.4
    apply: [beta]
    cohesion_otherwise: 2.5e9
  standard-r125:
    kind: rupture
    needs: [fault-r125-critical, fault-waves-wide]
    incite: {x: 0.0, z: 0.0, count: 12}
    limits: *limits
    dt_fraction: 0.4
  barrier-r125:
    kind: rupture
    needs: [fault-r125-critical, fault-waves-wide]
    incite: {x: 0.0, z: 0.0, count: 12}
    limits: *limits
    barrier: *barrier
    dt_fraction: 0.4

  # Resolution 0.625 m: 20 rows of 1,200.
  fault-r0625:
    kind: lattice
    material: fault-rock-r0625
    rows: 20
    columns: 1200
    radius: 0.625
  fault-r0625-bonds:
    kind: bond
    needs: fault-r0625
  fault-r0625-press:
    kind: press
    needs: fault-r0625-bonds
    dt_fraction: 0.4
    displacement: -0.1
    rate: 0.5
    end_columns: follow
  fault-r0625-preshear:
    kind: preshear
    needs: fault-r0625-press
    dt_fraction: 0.4
    displacement: -4.0
    rate: 5.0
    end_columns: follow
  fault-r0625-critical:
    kind: critical
    needs: fault-r0625-preshear
    dt_fraction: 0.4
    apply: [beta]
    cohesion_otherwise: 1.25e9
  # When the front reaches the end columns at this resolution, two elements of the bottom
  # row there are pressed 54.5% of their radius into each other, past the overlap guard's
  # default 50% (at 2.5 and 1.25 m they stay below it): relaxed for the two ruptures.
  standard-r0625:
    kind: rupture
    needs: [fault-r0625-critical, fault-waves-wide]
    incite: {x: 0.0, z: 0.0, count: 48}
    limits: *limits
    dt_fraction: 0.4
    guards: &relaxed {overlap_fraction: 0.8}
  barrier-r0625:
    kind: rupture
    needs: [fault-r0625-critical, fault-waves-wide]
    incite: {x: 0.0, z: 0.0, count: 48}
    limits: *limits
    barrier: *barrier
    dt_fraction: 0.4
    guards: *relaxed

  # The P speed of each resolution, measured by a pulse along the 5-, 10- and 20-row strips with
  # their supports released (the rule says it does not change).
  waves:
    kind: wave-speed
    needs: fault-medium-bonds
    supports: free
    source: 50.0
    stations: &stations [25.0, 50.0, 75.0, 100.0]
    dt_fraction: 0.4
  fault-medium-bonds:
    kind: bond
    needs: fault
    between_supports: true
  fault-r125-medium-bonds:
    kind: bond
    needs: fault-r125
    between_supports: true
  waves-r125:
    kind: wave-speed
    needs: fault-r125-medium-bonds
    supports: free
    source: 50.0
    stations: *stations
    dt_fraction: 0.4
  fault-r0625-medium-bonds:
    kind: bond
    needs: fault-r0625
    between_supports: true
  waves-r0625:
    kind: wave-speed
    needs: fault-r0625-medium-bonds
    supports: free
    source: 50.0
    stations: *stations
    dt_fraction: 0.4

  # Each case's runs as one table, which `edem-pipe accuracy` reads.
  standard-study:
    kind: collect
    needs: [standard, standard-paper, standard-effects, standard-ledger, standard-r125,
            standard-r0625]
  barrier-study:
    kind: collect
    needs: [barrier, barrier-paper, barrier-effects, barrier-ledger, barrier-r125,
            barrier-r0625]
  # (the three P speeds side by side: results/accuracy/wave-study/collected.parquet)
  wave-study:
    kind: collect
    needs: [waves, waves-r125, waves-r0625]
    figures: [p_compression_m_per_s, p_tension_m_per_s, p_compression_computed_m_per_s, dt_s]
