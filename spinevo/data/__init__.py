"""Reference data shipped with the package (read through ``importlib.resources``, never downloaded).

``goes8/timeline.csv``: GOES-8's documented attitude and spin-state history, with its sources in
``goes8/SOURCE.md``.
"""
