# A small real pipeline: the paper's two geometries, ready for the stages that follow.
#   cargo run --release -- run pipelines/lattice-demo.yaml
pipeline: lattice-demo
seed: 2026

defaults:
  dt: 1.0e-4          # s
  integrator: verlet

materials:
  fault-rock:
    preset: paper-table-6-1     # Table 6.1, density from Vp = 3.05 km/s
  crust-rock:
    preset: paper-table-4-2-2   # Table 4.2.2

stages:
  fault:              # section 6.1: 5 rows of 300 discs, 894 inner and 606 support
    kind: lattice
    material: fault-rock
    rows: 5
    columns: 300
    radius: 2.5

  crust:              # section 4.2: 1,800 log-normal discs in walls and a frame
    kind: packing
    material: crust-rock
    count: 1800

  fault-bonds:        # 2.4.1: pore springs between neighbours within alpha*(ri + rj)
    kind: bond
    needs: fault
