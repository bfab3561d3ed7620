#!/usr/bin/env bash
# Three hosts in network namespaces of their own, on one L2 segment that exists only inside
# them: a camera host (10.77.0.1), a compute host (10.77.0.2: controller and quantizer, and the
# bridge) and a base host (10.77.0.3). No address outside them is ever used. Each host runs
# `facetrack launch --only` its components into its own run folder, as separate machines would,
# over UDP only: shared memory would cross the namespaces, which share /dev/shm.
#
#   three_hosts.sh FACETRACK_BIN SOURCE_DIR WORK_DIR DOMAIN robot|discovery-server LOSS_PERCENT
#
# Passes when the loop converges (the compute host's last |x_e| and |d_e| under 1.5 px) and the
# driver's watchdog never trips before the run's last 1.5 s. With LOSS_PERCENT > 0, that share of
# the packets between the compute and base hosts is dropped, both ways. The namespaces
# go however the script ends.
set -euo pipefail
bin=$1 src=$2 work=$3 domain=$4 profile_kind=$5 loss=$6
duration=20
tag="f$$"                       # namespace and link names stay unique per run (and short)
cam="${tag}cam" cmp="${tag}cmp" base="${tag}base"
# An earlier run's folders go (each run has its tag); this run's stay for a look after it.
rm -rf "$work"/f[0-9]*

cleanup() {
  for ns in "$cam" "$cmp" "$base"; do
    if ip netns list | grep -qw "$ns"; then
      for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -9 "$pid" 2>/dev/null || true; done
      ip netns del "$ns" 2>/dev/null || true
    fi
  done
}
trap cleanup EXIT

for ns in "$cam" "$cmp" "$base"; do
  ip netns add "$ns"
  ip -n "$ns" link set lo up
done
ip -n "$cmp" link add br0 type bridge
ip -n "$cmp" addr add 10.77.0.2/24 dev br0
ip -n "$cmp" link set br0 up
# Each veth pair is made inside the namespaces: nothing appears in this host's own.
ip -n "$cam" link add eth0 type veth peer name to-cam netns "$cmp"
ip -n "$base" link add eth0 type veth peer name to-base netns "$cmp"
ip -n "$cam" addr add 10.77.0.1/24 dev eth0
ip -n "$base" addr add 10.77.0.3/24 dev eth0
for ns in "$cam" "$base"; do
  ip -n "$ns" link set eth0 up
  ip -n "$ns" route add 224.0.0.0/4 dev eth0   # Fast DDS's discovery multicast stays on the segment
done
for port in to-cam to-base; do ip -n "$cmp" link set "$port" master br0 up; done
ip -n "$cmp" route add 224.0.0.0/4 dev br0
if [ "$loss" != 0 ]; then
  # Both ways between the base and the compute host, at the base. `tc netem` where the kernel has
  # it; this one's kernel has no sch_netem ("Specified qdisc kind is unknown"), and nftables'
  # random numbers drop the same share.
  if ! tc -n "$base" qdisc add dev eth0 root netem loss "${loss}%" 2>/dev/null; then
    ip netns exec "$base" nft -f - <<NFT
table inet loss {
  chain out { type filter hook output priority 0; ip daddr 10.77.0.2 numgen random mod 100 < $loss counter drop; }
  chain in { type filter hook input priority 0; ip saddr 10.77.0.2 numgen random mod 100 < $loss counter drop; }
}
NFT
  else
    tc -n "$cmp" qdisc add dev to-base root netem loss "${loss}%"
  fi
fi

secure=()
case "$profile_kind" in
  robot) profile="$src/config/fastdds_robot.xml" ;;
  robot-secure)
    # DDS Security across the hosts: one keystore made as the README says, each host its copy.
    profile="$src/config/fastdds_robot.xml"
    rm -rf "$work/keystore"
    printf 'extends: %s\ndomain: %s\n' "$src/config/sim.yaml" "$domain" > "$work/secure.yaml"
    { "$bin" keystore init "$work/keystore" && "$bin" keystore add "$work/keystore" &&
      "$bin" keystore permissions "$work/keystore" "$work/secure.yaml"; } > "$work/keystore.log" 2>&1 ||
      { echo "three_hosts: the keystore could not be made"; cat "$work/keystore.log"; exit 1; }
    for ns in "$cam" "$cmp" "$base"; do cp -a "$work/keystore" "$work/keystore-$ns"; done
    secure=(--set dds.secure=strict)
    ;;
  discovery-server)
    # The shipped profile with the server on the compute host: its launch runs the server.
    profile="$work/discovery_server.xml"
    sed 's|<address>127.0.0.1</address>|<address>10.77.0.2</address>|' "$src/config/fastdds_discovery_server.xml" > "$profile"
    ;;
  *) echo "three_hosts: unknown profile kind '$profile_kind'" >&2; exit 2 ;;
esac

start=$(( $(date +%s) + 2 ))
host() {  # namespace, address, components
  local ns=$1 address=$2 only=$3
  timeout -s KILL $((duration + 40)) ip netns exec "$ns" "$bin" launch "$src/config/sim.yaml" --only "$only" --run-dir "$work/$ns" --force \
    --set domain="$domain" --set clock=realtime --set duration="$duration" --set start_time="$start" \
    --set dds.profile="$profile" --set dds.interfaces="$address" --set dds.shared_memory=false \
    --set launch.status_period=0 "${secure[@]}" ${secure:+--set dds.keystore="$work/keystore-$ns"} \
    > "$work/$ns.log" 2>&1
}
host "$base" 10.77.0.3 base_tilt_driver & b=$!
host "$cmp" 10.77.0.2 tracking_controller,quantizer_robust_law & c=$!
host "$cam" 10.77.0.1 camera_face_detector & k=$!
status=0
for p in $b $c $k; do wait "$p" || status=$?; done
if [ "$status" != 0 ]; then
  echo "three_hosts: a host's launch failed ($status)"; tail -n 20 "$work"/*.log; exit 1
fi
if [ "$loss" != 0 ]; then
  # The loss happened: what was dropped, as the kernel counted it.
  dropped=$( (ip netns exec "$base" nft list table inet loss 2>/dev/null | grep -o 'packets [0-9]*' | awk '{s += $2} END {print s + 0}'))
  [ "$dropped" = 0 ] && dropped=$(tc -s -n "$base" qdisc show dev eth0 | grep -o 'dropped [0-9]*' | awk '{s += $2} END {print s + 0}')
  echo "three_hosts: $dropped packets dropped between the compute and base hosts"
  [ "$dropped" -gt 0 ] || { echo "three_hosts: no packet was dropped"; exit 1; }
fi
if [ "$profile_kind" = discovery-server ] && ! grep -q "^discovery_server | " "$work/$cmp.log"; then
  echo "three_hosts: the compute host's launch ran no discovery server"; exit 1
fi

python3 - "$work/$cmp/tracking_command.csv" "$work/$base/robot_state.csv" "$start" "$duration" "$loss" <<'PY'
import csv, sys
cmd_file, state_file, start, duration, loss = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
cmds = list(csv.DictReader(open(cmd_file)))
states = list(csv.DictReader(open(state_file)))
assert len(cmds) > 300, f"only {len(cmds)} tracking commands"
last = cmds[-1]
x_e, d_e = abs(float(last["x_e"])), abs(float(last["d_e"])) 
print(f"three_hosts: {len(cmds)} commands, last |x_e| {x_e:.3f} px, |d_e| {d_e:.3f} px; loss {loss}%")
assert x_e < 1.5 and d_e < 1.5, "the loop did not converge"
end_ns = (start + duration - 1.5) * 1e9
trips = [s for s in states if int(s["status"]) == 1 and int(s["stamp_ns"]) < end_ns]  # DRIVER_WATCHDOG_STOP
print(f"three_hosts: {len(states)} robot states, {len(trips)} with the watchdog stop")
assert not trips, f"the watchdog tripped at {trips[0]['stamp_ns']}"
PY
