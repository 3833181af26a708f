"""SDKs generated from openapi/openapi.json, used against a live server."""
