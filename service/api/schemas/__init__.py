"""Pydantic request and response models: the one source of truth for the wire schema."""
