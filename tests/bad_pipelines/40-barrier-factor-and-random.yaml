pipeline: bad
seed: 1
materials:
  rock: {preset: paper-table-6-1}
stages:
  fault: {kind: lattice, material: rock, rows: 5, columns: 20, radius: 2.5}
  bonds: {kind: bond, needs: fault}
  cut:
    kind: rupture
    needs: bonds
    incite: {x: 0, z: 0, count: 3}
    limits: {duration: 0.1, quiet_time: 0.05}
    barrier: {start: 50, factor: 1.2, random: [1.0, 1.5], scale: [cohesion]}
