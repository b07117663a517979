"""The flexible satellite without a clock (numpy/numba only, never Exudyn).

:mod:`~spinevo.appendage.model` reduces a structure to one :class:`ReducedSatellite` (point clouds,
Craig–Bampton bases, mass properties); :mod:`~spinevo.appendage.quasistatic` solves the appendages'
response to a rigid body's inertial field; :mod:`~spinevo.appendage.steady` the steady deformed spin;
:mod:`~spinevo.appendage.invariants` the energy and momentum of a flexible state in closed form.
"""
