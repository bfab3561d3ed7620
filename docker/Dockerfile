# facetrack's image: a build stage that installs with scripts/setup --build (the set-up script CI
# runs) and builds the facetrack program, and a runtime stage with only the libraries that
# program links, Fast DDS's discovery server, OpenCV's detector data, and a non-root user.
# Build from the repository root (docs/deployment.md, "Docker"):
#   buildah build --isolation chroot --network host -f docker/Dockerfile -t facetrack:latest .
#   docker build -f docker/Dockerfile -t facetrack:latest .
# The base is pinned by tag; scripts/docker-image makes it locally with debootstrap when no
# registry is reachable.
ARG BASE=debian:12.15-slim

FROM ${BASE} AS build
WORKDIR /opt/facetrack
# The set-up script alone first, so a change to the sources does not install everything again.
COPY scripts/setup scripts/setup
# binutils: objdump, for docker/runtime-packages.
RUN scripts/setup --build && apt-get install -y -qq --no-install-recommends binutils && rm -rf /var/lib/apt/lists/*
COPY . .
RUN rm -rf build && cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DFACETRACK_BUILD_TESTS=OFF -DFACETRACK_BUILD_BENCH=OFF \
 && cmake --build build --target facetrack \
 && docker/runtime-packages build/apps/facetrack/facetrack > /runtime-packages \
 && printf 'fastdds-tools\nopencv-data\n' >> /runtime-packages

FROM ${BASE} AS runtime
COPY --from=build /runtime-packages /tmp/runtime-packages
RUN apt-get update -qq \
 && xargs -a /tmp/runtime-packages apt-get install -y -qq --no-install-recommends \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages \
 && useradd --create-home --uid 1000 --user-group facetrack \
 && mkdir -p /opt/facetrack/runs && chown facetrack:facetrack /opt/facetrack/runs
# The same paths as in the build stage: the program's default profile is /opt/facetrack/config's.
COPY --from=build /opt/facetrack/build/apps/facetrack/facetrack /usr/local/bin/facetrack
COPY --from=build /opt/facetrack/config /opt/facetrack/config
WORKDIR /opt/facetrack
USER facetrack
ENTRYPOINT ["facetrack"]
CMD ["run", "config/sim.yaml"]
