# Tests of the 5-DOF biped walking controllers (issue 9).
