# A plate clamped at one end, vibrating in its first bending mode (Gray, Monaghan & Swift 2001):
# its period against thin-plate theory (0.254 s for these values). Run it as validated with
#   torchsph +experiment=oscillating_plate
# (scheme=solid_plain operator=kgc kernel.h_over_dx=1.0, float64); scene.tip_speed=0.01 needs scheme=solid.
name: oscillating_plate
dx: 0.002               # particle spacing (m): 10 particles across the thickness
length: 0.2             # L (m), from the clamp to the free end
thickness: 0.02         # H (m)
rho0: 1000.0            # kg/m^3
youngs_modulus: 2.0e+6  # E (Pa)
poisson_ratio: 0.3975
tip_speed: 0.001        # V_f: the free end starts at V_f c0, c0 = sqrt(K / rho0) (tip amplitude 1.2 % of L)
clamp_layers: 4         # columns of clamped particles behind x = 0
periods: 2.25           # the default run's length in thin-plate periods
formulation: ul          # ul: updated-Lagrangian SPH; tl: total-Lagrangian (reference neighbours, no tensile instability)
