# simcov deployed: PostgreSQL, the four mission services, the dashboard,
# and a `cli` container that runs missions and sweeps against them (its
# agents run as processes inside it). See docs/deployment.md.
#
#   docker compose -f docker/docker-compose.yml up -d --build
#   docker compose -f docker/docker-compose.yml run --rm cli        # one mission
#   docker compose -f docker/docker-compose.yml run --rm cli simcov sweep ...
#
# Every setting comes from the environment (or an .env file next to this
# one); the defaults below are for a single host. Each container's command
# reads its settings from its own environment at start.

x-simcov: &simcov
  image: simcov:${SIMCOV_TAG:-latest}
  build:
    context: ..
    dockerfile: docker/Dockerfile
  restart: unless-stopped
  init: true

x-probe: &probe
  interval: 5s
  timeout: 5s
  retries: 12
  start_period: 5s

services:
  postgres:
    image: postgres:15
    environment:
      POSTGRES_DB: simcov
      POSTGRES_USER: simcov
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:-simcov}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U simcov -d simcov"]
      <<: *probe
    restart: unless-stopped

  world:
    <<: *simcov
    command: ["sh", "-c", "exec simcov-world --listen \"$$SIMCOV_LISTEN\" --log-level \"$$SIMCOV_LOG_LEVEL\""]
    environment:
      SIMCOV_LISTEN: 0.0.0.0:50051
      SIMCOV_LOG_LEVEL: ${SIMCOV_LOG_LEVEL:-info}
    healthcheck:
      test: ["CMD", "simcov-probe", "127.0.0.1:50051"]
      <<: *probe

  perception:
    <<: *simcov
    command: ["sh", "-c", "exec simcov-perception --listen \"$$SIMCOV_LISTEN\" --world \"$$SIMCOV_WORLD\" --log-level \"$$SIMCOV_LOG_LEVEL\""]
    environment:
      SIMCOV_LISTEN: 0.0.0.0:50052
      SIMCOV_WORLD: world:50051
      SIMCOV_LOG_LEVEL: ${SIMCOV_LOG_LEVEL:-info}
    depends_on:
      world:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "simcov-probe", "127.0.0.1:50052"]
      <<: *probe

  constellation:
    <<: *simcov
    command: ["sh", "-c", "exec simcov-constellation --listen \"$$SIMCOV_LISTEN\" --log-level \"$$SIMCOV_LOG_LEVEL\""]
    environment:
      SIMCOV_LISTEN: 0.0.0.0:50053
      SIMCOV_LOG_LEVEL: ${SIMCOV_LOG_LEVEL:-info}
    ports:
      # Remote constellation requests (`simcov constellation --address`).
      - "${SIMCOV_CONSTELLATION_PORT:-50053}:50053"
    healthcheck:
      test: ["CMD", "simcov-probe", "127.0.0.1:50053"]
      <<: *probe

  broker:
    <<: *simcov
    command: ["sh", "-c", "exec simcov-broker --listen \"$$SIMCOV_LISTEN\" --log-level \"$$SIMCOV_LOG_LEVEL\""]
    environment:
      SIMCOV_LISTEN: 0.0.0.0:50054
      SIMCOV_LOG_LEVEL: ${SIMCOV_LOG_LEVEL:-info}
    healthcheck:
      test: ["CMD", "simcov-probe", "127.0.0.1:50054"]
      <<: *probe

  dashboard:
    <<: *simcov
    command: ["sh", "-c", "exec simcov-dashboard --listen \"$$SIMCOV_LISTEN\" --log-level \"$$SIMCOV_LOG_LEVEL\""]
    environment:
      SIMCOV_LISTEN: 0.0.0.0:8080
      SIMCOV_DB: postgresql://simcov:${POSTGRES_PASSWORD:-simcov}@postgres:5432/simcov
      SIMCOV_LOG_LEVEL: ${SIMCOV_LOG_LEVEL:-info}
    ports:
      - "${SIMCOV_DASHBOARD_PORT:-8080}:8080"
    depends_on:
      postgres:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "simcov-dashboard", "--probe", "127.0.0.1:8080"]
      <<: *probe

  # Missions and sweeps against the services above; not started by `up`.
  # The default command runs one mission and stores it; give your own to
  # run anything else (`... run --rm cli simcov sweep ...`).
  cli:
    <<: *simcov
    profiles: ["cli"]
    restart: "no"
    command: ["sh", "-c", "exec simcov run --scenario \"$$SIMCOV_SCENARIO\" --drones \"$$SIMCOV_DRONES\" --k \"$$SIMCOV_K\" --variant \"$$SIMCOV_VARIANT\" --seed \"$$SIMCOV_SEED\" --world \"$$SIMCOV_WORLD\" --perception \"$$SIMCOV_PERCEPTION\" --constellation \"$$SIMCOV_CONSTELLATION\" --broker \"$$SIMCOV_BROKER\" --log-level \"$$SIMCOV_LOG_LEVEL\""]
    environment:
      SIMCOV_DB: postgresql://simcov:${POSTGRES_PASSWORD:-simcov}@postgres:5432/simcov
      SIMCOV_WORLD: world:50051
      SIMCOV_PERCEPTION: perception:50052
      SIMCOV_CONSTELLATION: constellation:50053
      SIMCOV_BROKER: broker:50054
      SIMCOV_SCENARIO: ${SIMCOV_SCENARIO:-/usr/share/simcov/scenarios/a.yaml}
      SIMCOV_DRONES: ${SIMCOV_DRONES:-4}
      SIMCOV_K: ${SIMCOV_K:-2}
      SIMCOV_VARIANT: ${SIMCOV_VARIANT:-AD}
      SIMCOV_SEED: ${SIMCOV_SEED:-1}
      SIMCOV_LOG_LEVEL: ${SIMCOV_LOG_LEVEL:-warn}
    depends_on:
      postgres:
        condition: service_healthy
      world:
        condition: service_healthy
      perception:
        condition: service_healthy
      constellation:
        condition: service_healthy
      broker:
        condition: service_healthy

volumes:
  pgdata:
