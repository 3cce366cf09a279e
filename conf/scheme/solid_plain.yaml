# Solids without the artificial stress: Monaghan's artificial viscosity only on updated-Lagrangian
# bodies (to see the tensile instability), and the hourglass control on total-Lagrangian ones.
name: solid_plain
solid_alpha: null      # artificial viscosity coefficient of the solids; null: the scene's (1.0; taylor_bar 0.2)
xsph_epsilon: 0.5      # effects=[xsph]: the smoothed drift velocity's epsilon (Monaghan 1989)
smoothing_alpha: 0.05  # effects=[conservative_smoothing]: the fraction of the neighbours' mean velocity taken per step
hourglass_alpha: null  # total-Lagrangian bodies: the hourglass control's alpha (Ganzenmueller 2015); null: the scene's (10; kalthoff_winkler 3)
contact_stiffness: 1.0  # effect contact (rubber_rings with scene.formulation=tl): the penalty, in units of E*
