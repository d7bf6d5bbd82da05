pipeline: bad
seed: 1
stages:
  fault:
    kind: lattice
    material: {preset: paper-table-6-1, k_en: .nan}
    rows: 5
    columns: 20
    radius: 2.5
