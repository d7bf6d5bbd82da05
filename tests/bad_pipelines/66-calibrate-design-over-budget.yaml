pipeline: bad
seed: 1
materials:
  rock: {preset: paper-table-6-1, c_en: 2.0e6}
stages:
  fault: {kind: lattice, material: rock, rows: 5, columns: 20, radius: 2.5}
  bonds: {kind: bond, needs: fault, between_supports: true}
  waves: {kind: wave-speed, needs: bonds, supports: free, source: 20.0, stations: [20.0, 40.0, 60.0]}
  fit:
    kind: calibrate
    cases: [waves]
    free:
      density: {range: [150.0, 450.0], set: ["fault:material.density"]}
      law: {choices: {a: 1, b: 2, c: 3}, set: ["fault:rows"]}
    targets: [{case: waves, figure: p_tension_m_per_s, value: 1400.0, tolerance: 10.0}]
    design: 8
    evaluations: 20
