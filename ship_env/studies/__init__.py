"""The papers' studies, on top of the library: predictability, sensitivity, the adaptive predictor.

Nothing in :mod:`ship_env.motion` or :mod:`ship_env.envs` imports from here.
"""
