# Pure copper at 300 K (SI; Incropera & DeWitt, Fundamentals of Heat and Mass Transfer, Table A.1).
kind: material
rho0: 8933.0          # kg/m^3
conductivity: 401.0   # W/(m K)
heat_capacity: 385.0  # J/(kg K)
