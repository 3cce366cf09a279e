# Two slabs of different conductivity and heat capacity brought into contact at x = 0 (1-D). While both
# behave as semi-infinite the contact stays at T_c = (e_h T_h + e_c T_c0) / (e_h + e_c), e = sqrt(k rho c),
# and each side follows an erf profile (torchsph.analytic.contact_temperature). Runs in about 2 s.
name: heat_slabs
dx: 0.001          # particle spacing (m)
length: 0.1        # length of each slab (m)
t_hot: 350.0       # initial temperature of the slab at x < 0 (K)
t_cold: 300.0      # initial temperature of the slab at x > 0 (K)
k_hot: 4.0         # conductivity of the hot slab (W/(m K))
rho_c_hot: 1.0e+6   # volumetric heat capacity of the hot slab (J/(m^3 K))
k_cold: 1.0
rho_c_cold: 2.0e+6
