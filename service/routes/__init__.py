"""Thin routers: request model -> adapters -> response. No math here."""
