"""How the server of ``csgpt serve`` behaves: its limits and the decoding settings it gives."""

from __future__ import annotations

from dataclasses import dataclass, field

from csgpt.complete.settings import DecodingConfig
from csgpt.serve.parts import UploadLimits

__all__ = ["ServeOptions"]


@dataclass(frozen=True)
class ServeOptions:
    """How the server behaves.

    Attributes:
        limits: the largest uploads.
        completion: the sampling settings a request gets unless it asks for others.
        max_candidates: the most candidates a request may ask for.
        max_new_tokens: the most new tokens a request may ask for.
        max_time_limit: the most seconds a request may ask for.
        keep_jobs: finished jobs (and their results) held in memory; the oldest go first.
        max_pending: jobs one lane may hold queued or running before it answers 503.
        hosts: Host names to answer to besides loopback names and the address the server listens
            on (the name ``--host`` gives, when it is a name).
        api_docs: serve the API's documentation at ``/docs`` and its schema at ``/openapi.json``.
    """

    limits: UploadLimits = field(default_factory=UploadLimits)
    completion: DecodingConfig = field(default_factory=DecodingConfig)
    max_candidates: int = 32
    max_new_tokens: int = 2048
    max_time_limit: float = 600.0
    keep_jobs: int = 100
    max_pending: int = 64
    hosts: tuple[str, ...] = ()
    api_docs: bool = False
