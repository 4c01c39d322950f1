# simcov images: one multi-stage build gives every binary (services, agent,
# CLI, dashboard, probe) in a slim Debian 12 runtime image.
#
#   docker build -f docker/Dockerfile -t simcov .
#
# No configuration or secret is baked in: containers take their addresses,
# database and log level from the environment (docker/docker-compose.yml).

# ---- build: Debian 12 with the packages of scripts/deps.txt -----------------
FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive
COPY scripts/deps.txt /tmp/deps.txt
RUN apt-get update \
    && grep -v '^#' /tmp/deps.txt | xargs apt-get install -y --no-install-recommends \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN rm -rf build* var \
    && cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
    && cmake --build /build --target simcov simcov-world simcov-perception \
         simcov-constellation simcov-broker simcov-agent simcov-dashboard simcov-probe
# The binaries, and the Debian packages of the shared libraries they load
# (found with ldd and dpkg, so the runtime stage installs exactly those).
RUN mkdir -p /out/bin \
    && for b in simcov simcov-world simcov-perception simcov-constellation \
         simcov-broker simcov-agent simcov-dashboard simcov-probe; do \
         cp "/build/bin/$b" /out/bin/; done \
    && for b in /out/bin/*; do ldd "$b"; done \
       | awk '$2 == "=>" && $3 ~ /^\// { print $3 }' | sort -u > /tmp/libs.txt \
    && while read -r lib; do \
         dpkg -S "$lib" 2>/dev/null || dpkg -S "/usr$lib" 2>/dev/null \
           || dpkg -S "${lib#/usr}" 2>/dev/null \
           || { echo "no package holds $lib" >&2; exit 1; }; \
       done < /tmp/libs.txt > /tmp/owners.txt \
    && cut -d: -f1 /tmp/owners.txt | sort -u > /out/runtime-packages.txt

# ---- runtime: binaries, their libraries, the scenarios -----------------------
FROM debian:12-slim AS runtime
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /out/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update \
    && xargs -a /tmp/runtime-packages.txt apt-get install -y --no-install-recommends \
    && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
    && useradd --system --create-home --home-dir /var/lib/simcov simcov
COPY --from=build /out/bin/ /usr/local/bin/
COPY scenarios/ /usr/share/simcov/scenarios/
USER simcov
WORKDIR /var/lib/simcov
ENV SIMCOV_VAR_DIR=/var/lib/simcov/var
CMD ["simcov", "--help"]
