"""Running the service: settings, ``python -m service``, listeners, logs, readiness.

Imports nothing of :mod:`service.api` or :mod:`service.wire`; :mod:`service.app`
joins the two.
"""
