# A fully periodic 15 mm box holding 27 spheres of 5 mm on a 5 mm lattice (just
# touching, with small random velocities), squeezed slowly in constant-volume pure
# shear: x shrinks at 0.05 /s, y grows to keep the volume. Particles are not remapped
# with the box (only their periodic images are, LAMMPS `remap v`), so the squeeze
# enters through the contacts across the x boundary; by the end (strain 1e-4, 1.5 um)
# the x-chains carry about 170 N per contact (overlap 0.3-0.5 um).
description: periodic box of 27 spheres in pure shear
steps: 40000
output_every: 4000
dt_safety: 0.2
local_damping: 0.7
periodic:
  axes: [x, y, z]
  lo: [0, 0, 0]        # m
  hi: [0.015, 0.015, 0.015]
  pure_shear:
    rate: 0.05          # 1/s, engineering strain rate of the compressed axis
    compress_axis: x
    extend_axis: y
particles:
  - {position: [0.0025, 0.0025, 0.0025], velocity: [-0.0007, -0.0014, 0.0006], radius: 0.0025}
  - {position: [0.0025, 0.0025, 0.0075], velocity: [-0.00171, 0.00014, -0.00054], radius: 0.0025}
  - {position: [0.0025, 0.0025, 0.0125], velocity: [-0.00177, 3e-05, -0.00185], radius: 0.0025}
  - {position: [0.0025, 0.0075, 0.0025], velocity: [-0.00027, -0.00172, -0.00164], radius: 0.0025}
  - {position: [0.0025, 0.0075, 0.0075], velocity: [-0.0003, 0.00131, -0.0015], radius: 0.0025}
  - {position: [0.0025, 0.0075, 0.0125], velocity: [-0.00111, 0.00051, 0.00179], radius: 0.0025}
  - {position: [0.0025, 0.0125, 0.0025], velocity: [0.00031, -0.00041, 0.00191], radius: 0.0025}
  - {position: [0.0025, 0.0125, 0.0075], velocity: [-0.00181, 0.00143, -0.00084], radius: 0.0025}
  - {position: [0.0025, 0.0125, 0.0125], velocity: [-0.00142, -0.00153, -0.00077], radius: 0.0025}
  - {position: [0.0075, 0.0025, 0.0025], velocity: [0.00126, -0.00128, 0.00033], radius: 0.0025}
  - {position: [0.0075, 0.0025, 0.0075], velocity: [0.00056, -0.00051, 0.00019], radius: 0.0025}
  - {position: [0.0075, 0.0025, 0.0125], velocity: [-0.00175, -0.00176, -0.00118], radius: 0.0025}
  - {position: [0.0075, 0.0075, 0.0025], velocity: [0.00072, -0.00029, -0.00074], radius: 0.0025}
  - {position: [0.0075, 0.0075, 0.0075], velocity: [0.00034, -0.00019, -0.0008], radius: 0.0025}
  - {position: [0.0075, 0.0075, 0.0125], velocity: [0.00118, 0.0008, -0.00102], radius: 0.0025}
  - {position: [0.0075, 0.0125, 0.0025], velocity: [0.0003, 0.0001, 0.0015], radius: 0.0025}
  - {position: [0.0075, 0.0125, 0.0075], velocity: [0.00092, -0.00085, 0.00192], radius: 0.0025}
  - {position: [0.0075, 0.0125, 0.0125], velocity: [-0.00153, -0.00033, 0.00103], radius: 0.0025}
  - {position: [0.0125, 0.0025, 0.0025], velocity: [-0.00139, -4e-05, -0.00184], radius: 0.0025}
  - {position: [0.0125, 0.0025, 0.0075], velocity: [0.00067, 0.00106, 0.00029], radius: 0.0025}
  - {position: [0.0125, 0.0025, 0.0125], velocity: [0.0015, -0.00075, 0.00078], radius: 0.0025}
  - {position: [0.0125, 0.0075, 0.0025], velocity: [0.00038, 0.00032, -0.00018], radius: 0.0025}
  - {position: [0.0125, 0.0075, 0.0075], velocity: [0.00136, 0.00178, -0.0001], radius: 0.0025}
  - {position: [0.0125, 0.0075, 0.0125], velocity: [0.00066, -0.00176, 0.00081], radius: 0.0025}
  - {position: [0.0125, 0.0125, 0.0025], velocity: [0.00059, 0.00197, 0.00129], radius: 0.0025}
  - {position: [0.0125, 0.0125, 0.0075], velocity: [-0.00086, -0.00046, 0.00067], radius: 0.0025}
  - {position: [0.0125, 0.0125, 0.0125], velocity: [-0.00191, -0.00015, -0.00133], radius: 0.0025}
