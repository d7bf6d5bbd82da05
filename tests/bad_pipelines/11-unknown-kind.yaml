pipeline: bad
seed: 1
materials:
  rock: {preset: paper-table-6-1}
stages:
  fault:
    kind: latice
    material: rock
