"""Plant of seed 002: a rigid, axisymmetric, rolling airframe with fin actuators, accelerometers and gyros."""
