# A 1-D bar hitting a rigid wall (its mirror image): contact stress rho0 c v for 2 L / c when elastic;
# with scene.yield_stress the elastic precursor and the plastic wave. Run with scheme=solid.
name: bar_impact
dx: 0.001               # particle spacing (m)
length: 0.1             # L (m)
width: 0.01             # across the bar (m; bar_impact_2d)
rho0: 7850.0            # kg/m^3
youngs_modulus: 2.0e+11 # E (Pa)
poisson_ratio: 0.0      # 0: c = sqrt(E / rho0) in uniaxial strain
yield_stress: null      # sigma_y (Pa); null: elastic
hardening_modulus: 0.0  # H (Pa) of the linear hardening (with a yield stress)
hugoniot_slope: 0.0      # s of the shock Hugoniot U_s = c0 + s u_p; above 1: the Mie-Grueneisen pressure
gruneisen: 0.0           # gamma0 of the Mie-Grueneisen pressure
speed: 10.0             # v (m/s) toward the wall
material: null          # a solid of conf/material (steel, copper, aluminium, rubber) in place of the constants
formulation: ul        # ul: updated-Lagrangian; tl: total-Lagrangian bars meeting by penalty contact
