# Kalthoff & Winkler's edge-impacted plate: two notches, the edge between them struck at 16.5 m/s; the
# cracks grow from the notch tips at about 70 degrees (Kalthoff 2000). Total-Lagrangian with fracture:
#   torchsph scene=kalthoff_winkler scheme=solid_plain
# summary.json gives each crack's angle and length; crack.png and the ParaView files show the damage.
name: kalthoff_winkler
dx: 0.002                 # particle spacing (m): 50 x 100 particles
width: 0.1                # the plate along the impact (m)
height: 0.2               # across it (m)
notch_length: 0.05        # m
notch_spacing: 0.05       # between the two notches (m)
rho0: 8000.0              # maraging steel 18Ni1900 (kg/m^3)
youngs_modulus: 1.9e+11   # E (Pa)
poisson_ratio: 0.3
fracture_energy: 2.213e+4 # G0 (J/m^2)
critical_stretch: null    # null: from G0 for a horizon of 3 dx (Ha & Bobaru 2010)
speed: 16.5               # the struck edge's velocity (m/s)
