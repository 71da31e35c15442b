"""The Navier-Stokes splash grid's declared numbers (seed slide 84), read by the input
generators and the tests: the Jacobi iteration count (water_ns_jacobi's `repeat`, which its
test checks against this), and the example splash list of the water scene.
"""
from __future__ import annotations

# Jacobi iterations of the pressure solve per step. Harris (GPU Gems 1 ch. 38.3) reports 40
# to 80 for a visually converged field; 20 keep a 256x256 frame's cost at ~20 cheap passes
# and leave the splash field's divergence well reduced (water_ns_jacobi's test measures it).
NS_JACOBI_ITERATIONS = 20

# The example objects splashing in the water scene (world x, z of the centre in m, radius m,
# plunge m/s = radial push, object velocity (x, z) m/s), near the camera at (0, 3, 4): the
# splash list texture holds them as texels (k, 0) = (x, z, r, plunge), (k, 1) = (v.x, v.z).
SPLASHES = (
    ((-2.0, -1.0), 1.2, 1.5, (0.8, -0.3)),
    ((2.5, 0.5), 0.8, 2.0, (0.0, 0.0)),
    ((1.0, -5.0), 1.5, 1.0, (-0.6, 0.4)),
    ((-4.0, -7.0), 1.0, 0.8, (0.3, 0.9)),
    ((5.0, -3.0), 0.6, 1.2, (0.0, -0.5)),
    ((-1.0, 1.5), 0.5, 0.5, (0.4, 0.4)),
    ((3.5, -9.0), 2.0, 0.6, (-0.2, 0.0)),
    ((-6.0, -2.0), 0.9, 1.0, (0.5, 0.1)),
)
