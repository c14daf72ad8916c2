"""The energy-autonomy task's models: sun, weather, shadows, battery, belief, campus.

Each module is one model, vectorised over robots with numpy (``docs/solar.md``
describes them, their parameters and equations). pvlib is imported by :mod:`.sun` only.
"""
