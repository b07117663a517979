"""The observer's side: synthetic light curves, their periods, and comparison with observations
(to be filled by the light-curve work; nothing here yet)."""
