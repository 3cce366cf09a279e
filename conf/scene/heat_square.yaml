# A solid square at t_initial inside walls held at t_wall (an isothermal boundary): its temperature
# against the Fourier series of torchsph.analytic.square_cooling.
name: heat_square
dx: 0.0025         # particle spacing (m)
side: 0.1          # side L (m)
t_initial: 350.0   # initial temperature of the square (K)
t_wall: 300.0      # temperature the walls hold (K)
conductivity: 1.0  # W/(m K)
rho_c: 1.0e+6       # volumetric heat capacity (J/(m^3 K))
wall_layers: 3
