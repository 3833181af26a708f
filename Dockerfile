# Rotation service image.
#
# The base is a build argument, so that the image also builds where the public
# registry cannot be reached (deploy/container-check.sh builds it on a local
# Debian base). Any base with python3 >= 3.11 and its venv module will do.
ARG BASE_IMAGE=python:3.12-slim

# --- build: a virtual environment with the dependencies, then the code ---------
FROM ${BASE_IMAGE} AS build
# Where pip finds the dependencies. Unset: the default index. For an offline
# build, PIP_NO_INDEX=1 and PIP_FIND_LINKS=<a folder of wheels mounted into the
# build> (see deploy/container-check.sh); or PIP_INDEX_URL=<a mirror>.
ARG PIP_INDEX_URL
ARG PIP_NO_INDEX
ARG PIP_FIND_LINKS
ENV PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PIP_NO_CACHE_DIR=1
RUN python3 -m venv /opt/venv
WORKDIR /src
# Dependencies first, in their own layer, from the lock (requirements.lock: every
# package pinned, with the sha256 of each of its files; see docs/deployment.md):
# the layer is rebuilt when the lock changes, not when the code does. pip checks
# every file against its hashes (--require-hashes), installs exactly what is
# locked (--no-deps: nothing resolved here), wheels only (nothing compiled), and
# pip check proves the locked set complete.
COPY requirements.lock ./
RUN /opt/venv/bin/pip install --no-cache-dir --require-hashes --no-deps --only-binary=:all: \
        -r requirements.lock \
    && /opt/venv/bin/pip check \
    && /opt/venv/bin/pip uninstall --yes pip setuptools \
    && /opt/venv/bin/python -c "import fastapi, numpy, orjson, pydantic_settings, uvicorn"
# The code is served from /app (not installed as a package): no build backend
# needed, and its bytecode compiled here, since the runtime cannot write it.
# service/api/conventions.md links to docs/conventions.md (the spec's description);
# the image holds the page itself in its place.
COPY service /app/service
COPY docs/conventions.md /src/conventions.md
RUN cp --remove-destination /src/conventions.md /app/service/api/conventions.md \
    && /opt/venv/bin/python -m compileall -q /app/service

# --- runtime: the base, the virtual environment, the code; no pip, no compiler --
FROM ${BASE_IMAGE}
RUN useradd --user-group --uid 10001 --no-create-home --home-dir /nonexistent \
        --shell /usr/sbin/nologin rotation
COPY --from=build /opt/venv /opt/venv
COPY --from=build /app /app
WORKDIR /app
ENV PATH=/opt/venv/bin:$PATH \
    PYTHONPATH=/app \
    PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    ROTATION_HOST=0.0.0.0 \
    ROTATION_PORT=8000
# Numeric, so that the orchestrator can tell it is not root (runAsNonRoot).
USER 10001:10001
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=10s --retries=3 \
    CMD ["python3", "-c", "import os, urllib.request; urllib.request.urlopen(f'http://127.0.0.1:{os.environ.get(\"ROTATION_PORT\", \"8000\")}/health', timeout=4)"]
# docker stop sends SIGTERM to PID 1, which is python itself (exec form, no
# shell in between): uvicorn stops accepting, lets the requests in flight finish
# (up to ROTATION_GRACEFUL_TIMEOUT, 8 s by default, under docker stop's 10 s)
# and exits; with ROTATION_WORKERS > 1 the supervisor passes the signal on.
STOPSIGNAL SIGTERM
CMD ["python3", "-m", "service"]
