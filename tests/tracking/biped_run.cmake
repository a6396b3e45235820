# Tests of running plans on the 5-DOF biped (issue 9 item 9).
