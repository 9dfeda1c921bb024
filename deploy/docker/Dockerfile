# One image for every col role (col-replay, col-learner, col-actor, col-env,
# col-train, col-launch, and fast-discovery-server from fastdds-tools). The
# command picks the role: `docker run col col-actor --env ...`; the entry point
# (entrypoint.sh) adds the DDS flags for the container's network.
# Build from the repository root:
#   docker build -f deploy/docker/Dockerfile -t col .
# deploy/docker/Dockerfile.dockerignore keeps build/ and .git/ out of the context (BuildKit).
FROM debian:12 AS build
WORKDIR /src
# The same dependency script as a bare-metal machine; first alone, so the layer
# is cached across source changes.
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
# COL_NATIVE_ARCH=OFF: the image must run on CPUs other than the build machine's.
RUN cmake --preset release -DCOL_NATIVE_ARCH=OFF -DCOL_BUILD_TESTS=OFF \
 && cmake --build --preset release -j"$(nproc)" \
 && mkdir -p /out/bin /out/share/col \
 && cp build/release/bin/col-* /out/bin/ \
 && cp -r deploy/fastdds /out/share/col/fastdds \
 && mkdir -p /out/share/col/netns \
 && cp deploy/netns/dds-profile.sh /out/share/col/netns/ \
 && cp deploy/topology.env /out/share/col/ \
 && cp deploy/docker/entrypoint.sh /out/bin/col-entrypoint

FROM debian:12-slim
# Runtime libraries of the binaries (their own dependencies come along), the
# Discovery Server, and iproute2 for the entry point's interface lookup.
RUN apt-get update -qq \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libfastrtps2.9 libprotobuf32 libspdlog1.10 libbox2d2 libgomp1 \
      fastdds-tools iproute2 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /out/bin/ /usr/local/bin/
COPY --from=build /out/share/col/ /usr/local/share/col/
# Demonstrations, checkpoints and metrics live on volumes (docker-compose.yml).
RUN mkdir -p /data/demos /data/checkpoints /data/run
WORKDIR /data
ENTRYPOINT ["col-entrypoint"]
CMD ["col-launch", "--help"]
