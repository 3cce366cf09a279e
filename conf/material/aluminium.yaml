# Pure aluminium at 300 K (SI; Incropera & DeWitt, Fundamentals of Heat and Mass Transfer, Table A.1).
kind: material
rho0: 2702.0          # kg/m^3
conductivity: 237.0   # W/(m K)
heat_capacity: 903.0  # J/(kg K)
