"""Return values (docs/methods.md 10): :mod:`~wxops.weather.extremes.analysis` runs the analysis
(``fit_extremes``, ``return_levels``); the fits are :mod:`~wxops.weather.extremes.gpd`,
:mod:`~wxops.weather.extremes.gev` and :mod:`~wxops.weather.extremes.weibull3`, the rest one
module per concept. Import names from the module that defines them."""
