pipeline: bad
seed: 1
materials:
  rock: {preset: paper-table-6-1}
stages:
  a: {kind: bond, needs: c}
  b: {kind: bond, needs: a}
  c: {kind: bond, needs: b}
