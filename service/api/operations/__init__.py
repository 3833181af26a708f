"""The endpoints, one :class:`~service.api.endpoint.Operation` each, grouped by router."""
