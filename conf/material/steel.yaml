# A structural carbon steel near room temperature (SI; the heated_tank scene's walls).
kind: material
rho0: 7850.0          # kg/m^3
conductivity: 45.0    # W/(m K)
heat_capacity: 490.0  # J/(kg K)
