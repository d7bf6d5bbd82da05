pipeline: bad
seed: 1
materials:
  rock: {preset: paper-table-6-1}
stages:
  crust: {kind: packing, material: rock, count: 1000000000000}
