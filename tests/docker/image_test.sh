#!/usr/bin/env bash
# The docker image, built and run here with no Docker engine (ctest Docker.*):
#   image  scripts/docker-image builds docker/Dockerfile with buildah (the pinned base made by
#          debootstrap); the runtime stage runs as a non-root user, holds no compiler, and runs
#          the composed simulation to convergence on its own domain, over loopback.
#   compose  docker-compose validates docker/compose.yaml, and it asks for a run folder per up.
# usage: image_test.sh SOURCE_DIR WORK_DIR DOMAIN image|compose
set -euo pipefail
src="$1" work="$2" domain="$3" what="$4"
fail() { echo "image_test: $*" >&2; exit 1; }
mkdir -p "$work"

if [ "$what" = compose ]; then
  cd "$src/docker"
  out="$(FACETRACK_RUN=compose-test FACETRACK_DOMAIN="$domain" docker-compose -f compose.yaml config)"
  # One image, built by one service; every component a service with host network and IPC.
  [ "$(grep -c '^    build:' <<<"$out")" -eq 1 ] || fail "not exactly one service builds the image"
  for c in camera_face_detector tracking_controller quantizer_robust_law base_tilt_driver; do
    grep -q "^  $c:" <<<"$out" || fail "no service $c"
  done
  [ "$(grep -c 'image: facetrack:latest' <<<"$out")" -eq 4 ] || fail "the services do not share one image"
  [ "$(grep -c 'network_mode: host' <<<"$out")" -eq 4 ] || fail "a service is not on the host network"
  [ "$(grep -c 'ipc: host' <<<"$out")" -eq 4 ] || fail "a service does not share the host's IPC (SHM)"
  [ "$(grep -c -- "- runs/compose-test" <<<"$out")" -eq 4 ] || fail "the services do not share the run folder"
  [ "$(grep -c -- "- domain=$domain" <<<"$out")" -eq 4 ] || fail "the domain does not come from FACETRACK_DOMAIN"
  # Without FACETRACK_RUN, compose refuses, naming it: no two ups share a folder by accident.
  if err="$(env -u FACETRACK_RUN docker-compose -f compose.yaml config 2>&1)"; then fail "config passed without FACETRACK_RUN"; fi
  grep -q "set FACETRACK_RUN" <<<"$err" || fail "the refusal does not name FACETRACK_RUN: $err"
  echo "compose: one image, four services on the host network and IPC, one run folder, domain $domain"
  exit 0
fi

export FACETRACK_BUILDAH_ROOT="$src/.cache/buildah"
store=(--root "$FACETRACK_BUILDAH_ROOT/storage" --runroot "$FACETRACK_BUILDAH_ROOT/run")
tag="localhost/facetrack:test"
"$src/scripts/docker-image" "$tag" >"$work/build.log" 2>&1 || { tail -n 30 "$work/build.log" >&2; fail "the image did not build (log: $work/build.log)"; }

user="$(buildah "${store[@]}" inspect --type image --format '{{.OCIv1.Config.User}}' "$tag")"
[ "$user" = facetrack ] || fail "the image runs as '$user', not facetrack"
base="$(sed -n 's/^ARG BASE=//p' "$src/docker/Dockerfile")"
case "$base" in *:*[0-9]*) ;; *) fail "the base '$base' is not pinned by a versioned tag" ;; esac

ctr="$(buildah "${store[@]}" from --pull=never "$tag")"
trap 'buildah "${store[@]}" rm "$ctr" >/dev/null 2>&1 || true' EXIT
in_image() { buildah "${store[@]}" run --isolation chroot --network host "$ctr" -- "$@"; }
[ "$(in_image id -u)" != 0 ] || fail "a command in the image runs as root"
tools="$(in_image sh -c 'for t in g++ cc cmake ninja fastddsgen java; do command -v $t; done; true')"
[ -z "$tools" ] || fail "the runtime stage holds build tools: $tools"
in_image sh -c 'command -v fast-discovery-server' >/dev/null ||
  fail "the runtime stage has no fast-discovery-server (the discovery-server profile needs it)"

# The composed simulation, inside the image, to convergence.
in_image facetrack run config/sim.yaml --run-dir runs/image-test --force --set domain="$domain" --set duration=20 \
  >"$work/run.log" 2>&1 || { cat "$work/run.log" >&2; fail "the composed simulation failed in the image"; }
summary="$(grep '^summary: composed' "$work/run.log")" || { cat "$work/run.log" >&2; fail "no summary"; }
echo "$summary"
d_e="$(sed -n 's/.*|d_e| \([0-9.]*\) px.*/\1/p' <<<"$summary")"
x_e="$(sed -n 's/.*final |x_e| \([0-9.]*\) .*/\1/p' <<<"$summary")"
awk -v d="$d_e" -v x="$x_e" 'BEGIN { exit !(d != "" && x != "" && d < 1.0 && x < 1.0) }' ||
  fail "the simulation in the image did not converge: |x_e| $x_e, |d_e| $d_e px (want both under 1 px)"
in_image test -s runs/image-test/summary.json || fail "no summary.json in the image's run folder"
size="$(buildah "${store[@]}" images --format '{{.Size}}' "$tag")"
echo "image: $tag from $base, $size, user $user, no build tools, converged (|x_e| $x_e, |d_e| $d_e px)"
