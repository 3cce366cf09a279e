# Updated-Lagrangian solids (terms.solids): Monaghan's artificial viscosity and the artificial stress
# against the tensile instability (Gray, Monaghan & Swift 2001).
name: solid
solid_alpha: null      # artificial viscosity coefficient of the solids; null: the scene's (1.0; taylor_bar 0.2)
stress_epsilon: 0.3    # artificial stress: R = -epsilon sigma+ / rho^2
stress_exponent: 4.0   # artificial stress: the exponent n of f_ij^n = (W(r) / W(dx))^n
xsph_epsilon: 0.5      # effects=[xsph]: the smoothed drift velocity's epsilon (Monaghan 1989)
smoothing_alpha: 0.05  # effects=[conservative_smoothing]: the fraction of the neighbours' mean velocity taken per step
hourglass_alpha: null  # total-Lagrangian bodies: the hourglass control's alpha (Ganzenmueller 2015); null: the scene's (10; kalthoff_winkler 3)
contact_stiffness: 1.0  # effect contact (rubber_rings with scene.formulation=tl): the penalty, in units of E*
