pipeline: bad
seed: 1
materials:
  rock: {preset: paper-table-4-2-2}
stages:
  crust:
    kind: packing
    material: rock
    count: 1000000
    width: 16000
    height: 8000
    mean_radius: 3.0
    sd_radius: 3.0
    min_radius: 2.9999999
    max_radius: 3.0000001
