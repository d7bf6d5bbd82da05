# The paper's experiments as one pipeline: "Computer Simulations of Dynamic Fracture and
# Rupture Propagation". Sections 4-5 (crust fracture) and 6-7 (rupture) share nothing but the
# kernel, so they are two independent branches of this graph.
#
#   cargo run --release -- run pipelines/paper.yaml
#
# What runs today: the models' geometry and pore springs. The experiments that follow
# (compress, shear-box, press, preshear, critical, rupture, barriers) plug in as further stages.
pipeline: paper
seed: 1998

defaults:
  dt: 1.0e-4            # s; the kernel refuses a dt above the stability bound
  integrator: verlet    # or paper (eq. 2.3.3-2.3.5)

materials:
  fault-rock:           # Table 6.1, density derived from Vp = 3.05 km/s (README)
    preset: paper-table-6-1
  crust-rock:           # Table 4.2.2
    preset: paper-table-4-2-2

stages:
  # Section 6.1: 1,500 discs of radius 2.5 m, 5 rows of 300 on a square lattice,
  # the top and bottom rows and the end columns supports (894 inner, 606 support).
  fault:
    kind: lattice
    material: fault-rock
    rows: 5
    columns: 300
    radius: 2.5

  # Section 2.4.1 on the fault model: pore springs within alpha*(ri + rj), alpha = 1.1.
  fault-bonds:
    kind: bond
    needs: fault

  # Section 4.2, Table 4.2.1: 1,800 inner discs with log-normal radii (eq. 4.2.1) placed
  # without overlap, in a ring of wall elements and an outer frame of 166 (README: the radii
  # are scaled so the count fits the 400 x 200 m box).
  crust:
    kind: packing
    material: crust-rock
    count: 1800
    width: 400
    height: 200
