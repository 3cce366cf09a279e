# The oscillating plate's plate under a static tip load, relaxed to rest by critical damping of its first
# mode: its deflection against Euler-Bernoulli (1.63 mm for these values). Run it as validated with
#   torchsph scene=cantilever scheme=solid_plain dtype=float64
# (total-Lagrangian, Wendland at the default h = 1.5 dx, the hourglass control).
name: cantilever
dx: 0.002               # particle spacing (m): 10 particles across the thickness
length: 0.2             # L (m), from the clamp to the free end
thickness: 0.02         # H (m)
rho0: 1000.0            # kg/m^3
youngs_modulus: 2.0e+6  # E (Pa)
poisson_ratio: 0.3975
load: 1.0               # P (N per metre of depth) on the tip column, downward
clamp_layers: 4         # columns of clamped particles behind x = 0
periods: 2.0            # the run's length in first-mode periods (0.254 s each)
formulation: tl         # tl: total-Lagrangian; ul: updated-Lagrangian (then add operator=kgc)
