"""Running a scenario: the chunked, checkpointed runner (:mod:`~spinevo.run.runner`), flexible windows,
progress display and interrupt handling."""
