"""ship-env: vessel motions in random seas, deck-motion forecasts, and Gymnasium tasks on top.

Installed as the distribution :data:`DISTRIBUTION` (``pip install ship-motion-gym``; the
name ``ship-env`` on PyPI is an unrelated project); imported as ``ship_env``.
"""

#: The distribution's name (pyproject.toml's ``name``): what ``pip install`` takes.
DISTRIBUTION = "ship-motion-gym"


def _version() -> str:
    """pyproject.toml's ``version``: from the installed distribution's metadata, else (a
    source tree that was never installed) from the pyproject.toml beside the package."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(DISTRIBUTION)
    except PackageNotFoundError:
        import tomllib
        from pathlib import Path

        pyproject = Path(__file__).resolve().parent.parent / "pyproject.toml"
        try:
            project = tomllib.loads(pyproject.read_text())["project"]
        except (OSError, KeyError, tomllib.TOMLDecodeError):
            return "0+unknown"
        return str(project["version"]) if project.get("name") == DISTRIBUTION else "0+unknown"


def __getattr__(name: str) -> str:
    """``ship_env.__version__``, looked up on first use (importlib.metadata costs ~20 ms)."""
    if name == "__version__":
        globals()["__version__"] = value = _version()
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _register_envs() -> None:
    """Register the Gymnasium ids on import (entry points are strings: nothing heavy loads here)."""
    from gymnasium.envs.registration import register, registry

    # max_episode_steps is the waiting limit: 600 steps = 60 s at the default dt = 0.1 s.
    envs = {
        "ShipLanding-v0": ("ship_env.envs.landing", "ShipLandingEnv", "ShipLandingVectorEnv", 600),
        "CraneTransfer-v0": ("ship_env.envs.crane", "CraneTransferEnv", "CraneTransferVectorEnv", 600),
    }
    for env_id, (module, single, vector, steps) in envs.items():
        if env_id not in registry:  # re-imports (e.g. importlib.reload) must not warn
            register(id=env_id, entry_point=f"{module}:{single}", vector_entry_point=f"{module}:{vector}",
                     max_episode_steps=steps)


_register_envs()
