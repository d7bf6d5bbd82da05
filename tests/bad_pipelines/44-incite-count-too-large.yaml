pipeline: bad
seed: 1
defaults: {dt: 1.0e-4}
materials:
  rock: {preset: paper-table-6-1, c_en: 2.0e6}
stages:
  fault: {kind: lattice, material: rock, rows: 5, columns: 20, radius: 2.5}
  bonds: {kind: bond, needs: fault}
  press: {kind: press, needs: bonds, displacement: -0.1, rate: 0.5}
  critical: {kind: critical, needs: press, apply: [beta]}
  rupture: {kind: rupture, needs: critical, incite: {x: 0.0, z: 0.0, count: 500}, limits: {duration: 0.1, quiet_time: 0.05}}
