pipeline: bad
seed: 1
materials:
  rock: {preset: paper-table-6-1}
stages:
  fault:
    kind: lattice
    material: rock
    rows: 100000
    columns: 100000
    radius: 2.5
