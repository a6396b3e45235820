# Running plans on the 5-DOF biped (issue 9 item 9): alternating legs, floating base in flight.
