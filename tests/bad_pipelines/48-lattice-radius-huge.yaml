pipeline: bad
seed: 1
materials:
  rock: {preset: paper-table-6-1}
stages:
  fault: {kind: lattice, material: rock, rows: 5, columns: 20, radius: 1.0e300}
