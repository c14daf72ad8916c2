"""The energy-autonomy task: its models (sun, weather, shadows, battery, belief, campus)
and the env ``mentor/SolarExploration-v0`` built on them (robot, task, simulation, env,
vector_env, rendering).

Each model is one module, vectorised over robots with numpy (``docs/solar.md``
describes them, their parameters and equations, and the env). pvlib is imported by
:mod:`.sun` only.
"""
