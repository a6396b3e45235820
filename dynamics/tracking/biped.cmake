# The 5-DOF biped walking controllers (issue 9 items 4-8): Garofalo-Ott feedback linearisation
# and multi-priority control over the bipedal SLIP template (slipstep::slip).
