"""Gymnasium tasks on the deck-motion core: ShipLanding-v0 and CraneTransfer-v0.

Where each thing lives:

* :mod:`ship_env.envs.config`: the keywords every task takes (:class:`TaskConfig`).
* :mod:`ship_env.envs.observation`: the observation's scales, layout and buffer.
* :mod:`ship_env.envs.contact`: the contact judge (where every touchdown, set-down and
  re-contact is judged).
* :mod:`ship_env.envs.task`: the batched task core (:class:`BatchedTask`,
  :class:`DescentTask`), one task over N envs.
* :mod:`ship_env.envs.gym`: the Gymnasium single and vector envs and the timeout wrapper.
* :mod:`ship_env.envs.landing`, :mod:`ship_env.envs.crane`: the two tasks and their envs.
* :mod:`ship_env.envs.rendering`: matplotlib frames; :mod:`ship_env.envs.sb3`: the
  stable-baselines3 adapter.

The ids are registered by ``import ship_env``; nothing is imported here, so loading an
env loads only what it needs.
"""
