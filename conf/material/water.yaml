# Liquid water near 300 K (SI). c0 is the scene's: a weakly compressible run picks about 10x its speeds.
kind: fluid
rho0: 1000.0          # kg/m^3 (996.5 at 300 K; 1000 as the validation scenes use)
conductivity: 0.6     # W/(m K)
heat_capacity: 4186.0 # J/(kg K)
