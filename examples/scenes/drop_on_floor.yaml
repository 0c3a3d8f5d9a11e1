# One 5 mm sphere falls onto a smooth 20 mm x 20 mm plate under gravity and comes to
# rest: a strong normal dashpot (beta_n = 0.9) kills the bounce, PFC local damping
# (alpha = 0.7) the rest. At rest the plate carries the sphere's weight:
# walls/force z = -m g = -1.701e-3 N.
description: sphere dropped on a floor, gravity, local damping
steps: 60000
output_every: 5000
dt: 5.0e-8              # s (dt_safety 0.2 gives 5.0e-8 s as well)
gravity: [0, 0, -9.81]  # m/s^2
local_damping: 0.7
contact:
  kn: 5.5e8             # N/m
  ks: 5.5e8             # N/m
  mu: 0.5
  mu_roll: 0.1
  beta_n: 0.9
walls:
  - name: floor
    centre: [0, 0, 0]   # m
    normal: [0, 0, 1]   # particles live on the +z side
    half_u: 0.01        # m
    half_v: 0.01        # m
    friction: 0.0
particles:
  - position: [0, 0, 0.00255]  # m: 0.05 mm above the floor
    velocity: [0, 0, -0.1]     # m/s
    radius: 0.0025             # m
    density: 2650              # kg/m^3
