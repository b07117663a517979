"""The seed paper's pipeline (AMOS 2019): tumbling field, FEM + Bouc-Wen dynamics, FFT/fit, SDOF energy.

Modules: :mod:`~spinevo.seed.acceleration` (eq. 6 and the general field),
:mod:`~spinevo.seed.fem_dynamics` (eqs. 3-5, 16-17, stiff integrator, energy ledger),
:mod:`~spinevo.seed.pipeline` (eqs. 8-10, 15, 18-25), :mod:`~spinevo.seed.printed` (the SDOF
stage from the paper's printed eqs. 19, 21-25), :mod:`~spinevo.seed.hypotheses` (readings of its
FEM stage against its K_system and peaks), :mod:`~spinevo.seed.figures` (plots).
Imports are lazy: ``import spinevo.seed`` pulls in no submodule.
"""
