# The simulated MIRA deployment: one image, one process per container, the same configs and ports
# as `mira up`. Host networking keeps every service on 127.0.0.1 exactly as configs/default.yaml says.
# A service is listed here once it is built (tests/integration/test_deployment.py checks this).
x-mira: &mira
  image: mira:latest
  build: .
  network_mode: host
  restart: "no"
  volumes:
    - ./configs:/app/configs:ro
    - ./runs:/app/runs
  environment:
    # No default: compose cannot generate a secret shared by the containers (as `mira up` does), and a default
    # here would be a public key. `MIRA_UDP__KEY=$(openssl rand -hex 32) docker-compose up`, or an .env file.
    MIRA_UDP__KEY: ${MIRA_UDP__KEY:?set MIRA_UDP__KEY to a deployment secret, e.g. the output of openssl rand -hex 32}

services:
  sim:
    <<: *mira
    command: ["sim"]
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request as u; u.urlopen('http://127.0.0.1:8740/healthz')"]
      interval: 2s
      retries: 30

  bridge:
    <<: *mira
    command: ["bridge"]
    depends_on:
      sim:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request as u; u.urlopen('http://127.0.0.1:8730/healthz')"]
      interval: 2s
      retries: 30

  behavior:
    <<: *mira
    command: ["behavior"]
    depends_on:
      bridge:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request as u; u.urlopen('http://127.0.0.1:8710/healthz')"]
      interval: 2s
      retries: 30

  rosco:
    <<: *mira
    command: ["rosco"]
    depends_on:
      behavior:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request as u; u.urlopen('http://127.0.0.1:8720/healthz')"]
      interval: 2s
      retries: 30

  cortex:
    <<: *mira
    command: ["cortex"]
    depends_on:
      rosco:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request as u; u.urlopen('http://127.0.0.1:8700/healthz')"]
      interval: 2s
      retries: 60
