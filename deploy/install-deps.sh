#!/usr/bin/env bash
# Installs the Debian 12 packages col needs to build, test and run. Idempotent:
# when everything is present it prints one line and touches nothing.
# Usage: deploy/install-deps.sh [--quiet] [--build-only]
#   --build-only   only what building col needs (BUILD_PACKAGES; the image's from-source build)
set -euo pipefail

# What building col needs (the container image's from-source build installs only these).
BUILD_PACKAGES=(
  g++ cmake ninja-build pkg-config
  ccache                                         # CI's fresh clone reuses earlier builds' objects
  libfastrtps-dev libfastcdr-dev fastdds-tools   # Fast DDS 2.9.1 and its CLI (shm clean, discovery server)
  libeigen3-dev                                  # neural networks
  libbox2d-dev                                   # LunarLander physics
  libprotobuf-dev protobuf-compiler              # every schema on the wire and on disk
  libcli11-dev                                   # flags
  libtomlplusplus-dev                            # TOML configs, parsed strictly (toml++)
  libspdlog-dev                                  # the one logging facility
  libgtest-dev libgmock-dev googletest           # unit and integration tests
  libbenchmark-dev                               # benchmarks
  libcairo2-dev libgif-dev fonts-dejavu-core     # col-env render: frames (Cairo), GIFs, the heads-up font
  libsdl2-dev                                    # col-pilot: the window, keyboard and game controllers
)
# What testing, CI and the tools around col need besides.
TOOL_PACKAGES=(
  clang-14 clang-format-14                       # thread-safety build (-Wthread-safety), format check
  libclang-rt-14-dev                             # libFuzzer and the sanitizers' runtimes (preset fuzz)
  xvfb xdotool                                   # tests/actors/pilot: a headless X display, real key events
  python3 python3-matplotlib                     # deploy/plot.py figures
  python3-dev pybind11-dev python3-pybind11      # the col Python module (python/, docs/python.md)
  python3-numpy python3-pytest                   # its arrays and its tests (tests/python, from ctest)
  iproute2 procps                                # network namespaces for multi-host tests; pgrep/ps
  iptables                                       # netns_faults_test.sh: loss (statistic) and delay (NFQUEUE) inside a test namespace
  docker-compose                                 # deploy/docker-compose.yml: validated by tests/deploy, run by the docker test
  docker.io                                      # the engine of the docker test (deploy/docker/engine.sh; no systemd needed)
  debootstrap                                    # deploy/docker/base-image.sh: the debian:12 base image without a registry
  openssl                                        # deploy/security/make-credentials.sh: DDS Security CA, identities, signed permissions
)

quiet=0
PACKAGES=("${BUILD_PACKAGES[@]}" "${TOOL_PACKAGES[@]}")
for arg in "$@"; do
  case "$arg" in
    --quiet) quiet=1 ;;
    --build-only) PACKAGES=("${BUILD_PACKAGES[@]}") ;;
    *) echo "install-deps: unknown argument '$arg'" >&2; exit 2 ;;
  esac
done

if [[ $(id -u) -ne 0 ]]; then
  SUDO=sudo
else
  SUDO=
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  [[ $quiet -eq 1 ]] || echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
