# facetrack on Debian 12: the same set-up script as a developer machine, then a Release build.
FROM debian:12
RUN apt-get update && apt-get install -y --no-install-recommends sudo ca-certificates && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/facetrack
COPY . .
RUN scripts/setup && rm -rf build && scripts/build
ENTRYPOINT ["/opt/facetrack/build/apps/facetrack/facetrack"]
CMD ["run", "config/sim.yaml"]
