# col's test topology in containers: a Discovery Server, col-replay,
# col-learner, N col-actor replicas (scale with --scale actor=N) and one
# evaluator, all from one image (deploy/docker/Dockerfile). Flags and profile
# names come from deploy/topology.env, the file the netns scripts read too:
#   docker build -f deploy/docker/Dockerfile -t col .
#   docker-compose --env-file deploy/topology.env -f deploy/docker-compose.yml \
#     run --rm demos                               # once: record demonstrations
#   docker-compose --env-file deploy/topology.env -f deploy/docker-compose.yml \
#     up -d --scale actor=4
# Shared memory: OFF across containers. Every col process uses the
# discovery-server profile (UDP only, SHM off), because containers without a
# shared IPC namespace cannot map each other's /dev/shm segments: with SHM on
# they would discover each other and then exchange no data. No multicast is
# needed either, so the same file works on overlay networks.
# docs/deploy.md explains the volumes, health checks and restart policies.
version: "3.9"

x-col-role: &col-role
  image: ${COL_IMAGE:-col:latest}
  env_file: topology.env
  environment: &col-env
    COL_DDS_PROFILE: ${COL_DS_PROFILE:?run with --env-file deploy/topology.env}
    COL_DDS_INTERFACE: eth0
    ROS_DISCOVERY_SERVER: discovery:${COL_DS_PORT:?run with --env-file deploy/topology.env}
  depends_on:
    - discovery
  networks:
    - colnet
  # A crash restarts the process; a clean exit (end of the run's budget) stays down.
  restart: on-failure

services:
  discovery:
    image: ${COL_IMAGE:-col:latest}
    env_file: topology.env
    command: fast-discovery-server -i ${COL_DS_ID:?run with --env-file deploy/topology.env} -l 0.0.0.0 -p ${COL_DS_PORT:?run with --env-file deploy/topology.env}
    networks:
      - colnet
    restart: unless-stopped
    healthcheck:
      test: ["CMD", "col-entrypoint", "health", "fast-discovery-server"]
      interval: 10s
      timeout: 5s
      retries: 3

  replay:
    <<: *col-role
    # --block-inserts, as col-launch runs it: the actors pace by insert credit, so the
    # learner's update-to-data ratio (--samples-per-insert) holds.
    command: col-replay ${COL_REPLAY_FLAGS:?run with --env-file deploy/topology.env} --block-inserts --demos /data/demos/demos.pb --checkpoint /data/checkpoints/replay.ckpt --checkpoint-seconds 60
    volumes:
      - demos:/data/demos:ro
      - checkpoints:/data/checkpoints
    healthcheck:
      # Alive, and its checkpoint rewritten within the last 3 periods.
      test: ["CMD", "col-entrypoint", "health", "col-replay", "/data/checkpoints/replay.ckpt", "180"]
      interval: 30s
      timeout: 5s
      retries: 3
      start_period: 120s

  learner:
    <<: *col-role
    command: col-learner ${COL_LEARNER_FLAGS:?run with --env-file deploy/topology.env} --out /data/run
    volumes:
      - checkpoints:/data/run/checkpoints
      - metrics:/data/run
    healthcheck:
      # Alive, and metrics.csv appended to within the last 5 minutes.
      test: ["CMD", "col-entrypoint", "health", "col-learner", "/data/run/metrics.csv", "300"]
      interval: 30s
      timeout: 5s
      retries: 3
      start_period: 300s

  actor:
    <<: *col-role
    # --actor-id and --seed come from the replica's address (entrypoint.sh).
    command: col-actor ${COL_ACTOR_FLAGS:?run with --env-file deploy/topology.env}
    healthcheck:
      test: ["CMD", "col-entrypoint", "health", "col-actor"]
      interval: 30s
      timeout: 5s
      retries: 3

  evaluator:
    <<: *col-role
    command: col-actor ${COL_EVALUATOR_FLAGS:?run with --env-file deploy/topology.env} --actor-id 1000
    healthcheck:
      test: ["CMD", "col-entrypoint", "health", "col-actor"]
      interval: 30s
      timeout: 5s
      retries: 3

  # One-off: docker-compose ... run --rm demos  (20 heuristic demonstrations).
  demos:
    image: ${COL_IMAGE:-col:latest}
    profiles: ["setup"]
    command: col-env record --env ${COL_ENV:?run with --env-file deploy/topology.env} --expert heuristic --episodes 20 --seed ${COL_SEED:?run with --env-file deploy/topology.env} --out /data/demos/demos.pb
    volumes:
      - demos:/data/demos
    network_mode: none

networks:
  colnet: {}

volumes:
  demos: {}
  checkpoints: {}
  metrics: {}
