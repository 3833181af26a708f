# Rotation service image. The base is a build argument so the image can be
# built from a local base where the public registry cannot be reached.
ARG BASE_IMAGE=python:3.12-slim

FROM ${BASE_IMAGE} AS build
WORKDIR /src
RUN python3 -m venv /opt/venv
ENV PATH=/opt/venv/bin:$PATH
# Dependencies first, in their own layer: read from pyproject.toml, so the
# layer is rebuilt only when the dependency list changes, not the code.
COPY pyproject.toml ./
RUN python3 -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies']))" > requirements.txt \
    && pip install --no-cache-dir -r requirements.txt
COPY README.md ./
COPY service ./service
RUN pip install --no-cache-dir --no-deps .

FROM ${BASE_IMAGE}
RUN useradd --system --uid 10001 --no-create-home rotation
COPY --from=build /opt/venv /opt/venv
ENV PATH=/opt/venv/bin:$PATH \
    PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    ROTATION_HOST=0.0.0.0 \
    ROTATION_PORT=8000
USER rotation
EXPOSE 8000
HEALTHCHECK --interval=10s --timeout=3s --start-period=10s --retries=3 \
    CMD ["python3", "-c", "import os, urllib.request; urllib.request.urlopen(f'http://127.0.0.1:{os.environ.get(\"ROTATION_PORT\", \"8000\")}/health', timeout=2)"]
# Exec form: python is PID 1 and gets SIGTERM; uvicorn then stops accepting
# and finishes the requests in flight before it exits.
CMD ["python3", "-m", "service"]
