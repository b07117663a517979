"""What a person looks at: standard PNG figures (:mod:`~spinevo.view.plots`, matplotlib) and the Rerun
stream (:mod:`~spinevo.view.stream`, the only module importing rerun)."""
