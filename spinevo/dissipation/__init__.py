"""Internal dissipation for the spin evolution: power laws P_d(spin state) (:mod:`~spinevo.dissipation.laws`),
the table of P_d built from the flexible model (:mod:`~spinevo.dissipation.table`) and the map between
flexible and rigid states (:mod:`~spinevo.dissipation.equivalent`).

Importing the package touches neither Exudyn nor the flexible model: the table imports the
numpy-only :mod:`spinevo.appendage`, and the direct Exudyn runs only when a table asks for them.
"""
