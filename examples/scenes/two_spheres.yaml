# Two 5 mm spheres meet head-on at 0.1 m/s each, no gravity. With a normal dashpot of
# 20 % of critical damping they separate slower than they came (restitution
# exp(-beta*pi/sqrt(1-beta^2)) = 0.53); the off-centre impact (0.5 mm in y) also sets
# them spinning through friction.
description: two spheres colliding, normal dashpot, friction
steps: 800
output_every: 8           # the impact lasts about 25 steps
dt_safety: 0.2          # dt = 0.2 x the stable step of the lighter sphere
contact:
  kn: 5.5e8             # N/m
  ks: 5.5e8             # N/m
  mu: 0.5
  mu_roll: 0.1
  beta_n: 0.2
particles:
  - position: [-0.00249, 0, 0]     # m: centres 5.005 mm apart, a 5 um gap
    velocity: [0.1, 0, 0]         # m/s
    radius: 0.0025                # m
  - position: [0.00249, 0.0005, 0]
    velocity: [-0.1, 0, 0]
    radius: 0.0025
