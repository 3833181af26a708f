"""The HTTP API: request and response schemas, the representation registry, endpoints.

Each endpoint is one :class:`~service.api.endpoint.Operation` (schema in, core
call, answer out); the rotation representations are declared once each in
:mod:`service.api.representations`, from which the request unions, the batch
fields, the dispatch to the core and the output assembly are all derived.
"""
