"""The observer's side: synthetic light curves, their periods, and comparison with observations.

``periods``: period analysis of any light curve (public API); ``compare``: ``spinevo compare``.
"""
