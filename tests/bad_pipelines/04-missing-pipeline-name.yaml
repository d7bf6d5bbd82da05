seed: 1
stages:
  fault: {kind: lattice, material: {preset: paper-table-6-1}, rows: 5, columns: 3, radius: 2.5}
