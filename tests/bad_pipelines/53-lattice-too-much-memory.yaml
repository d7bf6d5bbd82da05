pipeline: bad
seed: 1
materials:
  rock: {preset: paper-table-6-1}
stages:
  fault: {kind: lattice, material: rock, rows: 10, columns: 2000000, radius: 2.5}
