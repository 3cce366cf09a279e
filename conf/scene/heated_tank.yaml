# The hydrostatic tank with two bodies of water (warm above, cold below) in steel walls that conduct:
# the water stays at rest while heat flows between the layers and into the walls. The materials are
# named ones of conf/material: scene.wall_material=copper puts the water in copper walls.
name: heated_tank
dx: 0.05
depth: 1.0         # H (m)
width: 1.0         # W (m)
t_warm: 320.0      # the upper half of the water (K)
t_cold: 290.0      # the lower half (K)
t_wall: 300.0      # the walls at the start (K)
c0: null           # null: 10 sqrt(g H)
wall_layers: 3
fluid_material: water   # a material of kind fluid in conf/material
wall_material: steel     # steel, copper, aluminium (conf/material)
