"""The floor of a small call: a plain FastAPI ``async def`` GET, nothing else.

benchmarks/run.py serves it on stock uvicorn (h11, asyncio, no access log) and
compares the service's small calls with it: what any FastAPI app pays per
request before doing anything.
"""

from __future__ import annotations

from fastapi import FastAPI

app = FastAPI()


@app.get("/health")
async def health() -> dict[str, str]:
    return {"status": "ok"}
