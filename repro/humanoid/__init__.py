"""Persistent visual localization of a humanoid robot (Martínez, Castelán, Arechavaleta).

Modules, one job each:

``camera``      the small humanoid's camera (NAO top camera): intrinsics and mounting
``localization`` visible map points, noisy projections, PnP pose, the "lost" rule
``directions``  promising walking directions from the 3-D map (sec. 4, eqs 1-3)
``views``       synthetic future views P = K [R | t] at a horizon (sec. 5, eq 4)
``criteria``    eccentricity, dispersion, population and the goodness f = C w (eqs 5-7)
``evaluate``    directions + views + goodness for one camera pose (Algorithm 1, lines 5-8)
``literal``     per-point Python versions of the above, the slow obviously-correct reference
``cart_table``  the cart-table ZMP model (eq 8, Kajita et al. 2003)
``preview``     Kajita's ZMP preview control (LQR + preview gains from the Riccati equation)
``qp``          Herdt's velocity-reference QP with automatic footsteps (eq 10)
``walk``        walking simulation: CoM, footsteps, foot slippage, the camera pose
``controller``  Algorithm 1 (target-driven, persistent localization) and the centroid baseline
"""
