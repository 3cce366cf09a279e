# Two elastic rings driven into each other (Gray, Monaghan & Swift 2001): with scheme=solid (the
# artificial stress) they rebound whole; scheme=solid_plain shows the tensile instability.
name: rubber_rings
dx: 0.001               # particle spacing (m): 10 across a ring
inner_radius: 0.03      # m
outer_radius: 0.04      # m
gap: 0.002              # between the rings at the start (m)
rho0: 1000.0            # kg/m^3
youngs_modulus: 1.0e+7  # E (Pa)
poisson_ratio: 0.3975
speed: 0.059            # each ring's speed toward the other, in units of c0 = sqrt(K / rho0)
formulation: ul         # ul: updated-Lagrangian; tl: total-Lagrangian rings, kept apart by the effect contact
