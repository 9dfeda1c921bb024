# One image for every col role (col-replay, col-learner, col-actor, col-env,
# col-train, col-launch, and fast-discovery-server from fastdds-tools). The
# command picks the role: `docker run col col-actor ...`; the entry point
# (entrypoint.sh) adds the DDS flags for the container's network.
# Build from the repository root (the root .dockerignore keeps build trees out):
#   docker build -f deploy/docker/Dockerfile -t col .          # from source, ~20 min on 2 cores
# or from the binaries of the portable preset built on this Debian 12 host (what CI does):
#   cmake --preset portable && cmake --build --preset portable
#   docker build -f deploy/docker/Dockerfile --build-arg COL_PREBUILT=build/portable/bin -t col .
# Without a registry, deploy/docker/base-image.sh makes debian:12 first; a build whose engine
# has no route out for apt needs `docker build --network host` (docs/deploy.md).
# The runtime libraries alone, first: `docker build --target runtime -t col-runtime .` builds
# only this stage, so an engine can keep it tagged as a cache across image builds (the docker
# test does). Runtime libraries of the binaries (their own dependencies come along), the
# Discovery Server, and iproute2 for the entry point's interface lookup. col-pilot (a window
# and a person) is not in the image.
FROM debian:12-slim AS runtime
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libfastrtps2.9 libprotobuf32 libspdlog1.10 libbox2d2 libgomp1 \
      libtomlplusplus3 libcairo2 libgif7 fonts-dejavu-core \
      fastdds-tools iproute2 \
 && rm -rf /var/lib/apt/lists/*

FROM debian:12 AS build
# Empty: compile here. A folder of the context: take its binaries as they are (the portable
# preset's, built on Debian 12 against the same packages as the runtime stage installs).
ARG COL_PREBUILT=
WORKDIR /src
# The build half of the bare-metal dependency script; first alone, so the layer is cached
# across source changes. Skipped for prebuilt binaries.
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN if [ -z "$COL_PREBUILT" ]; then \
      deploy/install-deps.sh --build-only && rm -rf /var/lib/apt/lists/*; \
    fi
COPY . .
# The portable preset: -march=x86-64-v3, so the image runs on CPUs other than the build
# machine's (any x86-64 with AVX2 and FMA).
RUN set -e; \
    if [ -z "$COL_PREBUILT" ]; then \
      cmake --preset portable && cmake --build --preset portable -j"$(nproc)"; \
      bin=build/portable/bin; \
    else \
      bin=$COL_PREBUILT; \
    fi; \
    mkdir -p /out/bin /out/share/col/netns; \
    for b in col-replay col-learner col-actor col-env col-train col-launch; do \
      [ -x "$bin/$b" ] || { echo "$bin/$b is missing" >&2; exit 1; }; \
      cp "$bin/$b" /out/bin/; \
    done; \
    cp -r deploy/fastdds /out/share/col/fastdds; \
    cp deploy/netns/dds-profile.sh /out/share/col/netns/; \
    cp deploy/topology.env /out/share/col/; \
    cp deploy/docker/entrypoint.sh /out/bin/col-entrypoint

FROM runtime
COPY --from=build /out/bin/ /usr/local/bin/
COPY --from=build /out/share/col/ /usr/local/share/col/
# Fails the build, naming the library, when the list above lacks one the binaries link.
RUN if ldd /usr/local/bin/col-replay /usr/local/bin/col-learner /usr/local/bin/col-actor \
      /usr/local/bin/col-env /usr/local/bin/col-train /usr/local/bin/col-launch | grep "not found"; \
    then exit 1; fi \
 && col-replay --help >/dev/null
# Demonstrations, checkpoints and metrics live on volumes (docker-compose.yml).
RUN mkdir -p /data/demos /data/checkpoints /data/run
WORKDIR /data
ENTRYPOINT ["col-entrypoint"]
CMD ["col-launch", "--help"]
