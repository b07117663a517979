"""The free rigid body: Euler's equations and invariants (:mod:`~spinevo.rigid.euler`) and the
torque-free motion in Jacobi elliptic functions (:mod:`~spinevo.rigid.torquefree`). numpy/scipy only."""
