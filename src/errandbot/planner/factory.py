"""Planner backends by name, from the ``[planner]`` configuration.

The command line calls ``make_backend(cfg.planner)`` and never names a backend class itself.
Decision: backends are imported inside the branch that needs them, so choosing ``openai`` does
not import llama.cpp and choosing ``local`` does not import the HTTP client; nothing is loaded or
connected until ``start()``. Rejected alternative: an entry-point plugin registry, more machinery
than two backends need (a third is one more branch here).
"""

from __future__ import annotations

from errandbot.config import PLANNERS, PlannerConfig
from errandbot.errors import InputError
from errandbot.planner.base import PlanBackend


def make_backend(cfg: PlannerConfig) -> PlanBackend:
    """The configured planner backend, not started; the deterministic parser goes first when
    ``cfg.parser`` is set, with the model behind it for what it does not read when
    ``cfg.fallback`` (unset: not for ``local``). An unknown backend or a missing server URL is
    an ``InputError``."""
    backend: PlanBackend
    if cfg.backend == "local":
        from errandbot.planner.local import LocalModel, LocalPlanner

        backend = LocalPlanner(LocalModel(cfg.model_path, n_ctx=cfg.n_ctx))
    elif cfg.backend == "openai":
        if not cfg.base_url:
            raise InputError("planner backend 'openai' needs base_url")
        from errandbot.planner.openai import OpenAIPlanner

        backend = OpenAIPlanner(cfg.base_url, model=cfg.model, api_key_env=cfg.api_key_env,
                                timeout=cfg.timeout, retries=cfg.retries)
    else:
        raise InputError(
            f"unknown planner backend {cfg.backend!r} (known: {', '.join(PLANNERS)})"
        )
    if cfg.parser:
        from errandbot.planner.parse import RulesFirst

        fallback = cfg.fallback if cfg.fallback is not None else cfg.backend != "local"
        return RulesFirst(backend, fallback=fallback)
    return backend
