"""The observer's side: synthetic light curves of a satellite's facets seen from a ground site.

- :mod:`spinevo.observation.photometry` — reflected flux of the facets (Lambert + normalised
  Phong BRDF), apparent magnitude;
- :mod:`spinevo.observation.geometry` — observing sites, topocentric geometry, visibility,
  exposure sub-samples, photon + read noise;
- :mod:`spinevo.observation.lightcurve` — :func:`light_curve` from any attitude history,
  :func:`light_curve_at` from a run's result, :func:`synodic_period`;
- :mod:`spinevo.observation.periods` — period analysis of any light curve (public API);
- :mod:`spinevo.observation.compare` — ``spinevo compare``: simulated against observed periods and states.

Imports stay light: astropy and the integrator load when a light curve is computed.
"""

from spinevo.observation.lightcurve import light_curve, light_curve_at, phase_angle_bisector, synodic_period

__all__ = ["light_curve", "light_curve_at", "synodic_period", "phase_angle_bisector"]
