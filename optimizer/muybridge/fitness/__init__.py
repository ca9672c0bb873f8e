"""Fitness functions: the physics score (eq. 8.2-8.9) and the kinematic CMA score (§10.2.1)."""
