# One image for every MIRA service; docker-compose.yml runs one process per container.
FROM python:3.11-slim-bookworm

RUN apt-get update \
 && apt-get install -y --no-install-recommends espeak-ng sox libosmesa6 \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /app
ENV MIRA_HOME=/app \
    MUJOCO_GL=osmesa \
    PYTHONUNBUFFERED=1 \
    OMP_NUM_THREADS=1 \
    OPENBLAS_NUM_THREADS=1

# torch first, CPU build, pinned like the Makefile does.
RUN pip install --no-cache-dir torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu
COPY pyproject.toml README.md ./
COPY mira_common ./mira_common
COPY services ./services
COPY models ./models
RUN pip install --no-cache-dir -e .
COPY configs ./configs
COPY robots ./robots

ENTRYPOINT ["mira"]
