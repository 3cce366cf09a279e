# A slab heated through its face x = 0 by a constant heat flux from a heater wall, the far end insulated:
# its temperature against torchsph.analytic.flux_heating (1-D). Runs in about 2 s.
name: heated_slab
dx: 0.001          # particle spacing (m)
length: 0.1        # slab length (m)
t_initial: 300.0   # initial temperature (K)
heat_flux: 1000.0  # heat flux into the slab (W/m^2)
conductivity: 1.0  # W/(m K)
rho_c: 1.0e+6      # volumetric heat capacity (J/(m^3 K))
wall_layers: 3
