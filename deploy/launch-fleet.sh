#!/usr/bin/env bash
# A fleet over many hosts: a Fast DDS Discovery Server and srmt_learner on the learner's host,
# srmt_actor processes on the actor hosts (over ssh), optionally srmt_monitor, all with the
# multi-host profile (UDP, discovery through the server). One log per process in runs/<name>/;
# stops every process when the learner ends or on Ctrl-C / SIGTERM.
#
# Usage: deploy/launch-fleet.sh HOSTS [--name NAME] [--config YAML] [--set key=value]...
#          [--domain D] [--port P] [--max-env-steps N] [--max-seconds S] [--monitor]
#          [--secure] [--restart-learner] [--max-message-size BYTES]
#          [--weights-multicast GROUP[:PORT] | --weights-relay]
#          [--learner-arg ARG]... [--actor-arg ARG]...
#   --restart-learner: a learner that dies by a signal (kill -9, a crash) is started again
#     with --resume (its newest verified checkpoint); the actors carry on with the new one
#   --max-message-size BYTES: UDP datagrams of at most BYTES (default 64 KB). On lossy links
#     use the link's MTU less 28 (1472 for 1500): a 64 KB datagram is ~45 IP fragments and is
#     lost when any one is, so 10% frame loss loses ~99% of them (measured: the lossy actor
#     delivered nothing); costs CPU on clean links (docs/operations.md has both figures)
#   --weights-multicast GROUP[:PORT]: the actors read the weights on this IPv4 multicast group
#     (224.0.0.0/4; port default 7401 + 250 x domain, Fast DDS's user multicast port), so the
#     learner sends each version once for all of them instead of once per actor (unicast
#     stays for repairs and a lone reader). Needs a network that carries multicast between the
#     hosts (one L2 segment, or multicast routing); docs/scale.md has the figures
#   --weights-relay: where the network carries no multicast: on each actor host the first actor
#     takes the weights from the learner and passes them to the host's other actors over the
#     host's loopback interface (DDS domain + 1), so the learner sends each version once per
#     host; an actor whose relay is gone for 20 s (60 s if it never came) takes them from the
#     learner
# HOSTS: one process group per line, '#' comments:
#   <host> <role> <processes> <envs per actor> [<address>]
#   role learner (processes = 1) or actor; address: the IPv4 address the others reach the host
#   at (default: the host name; the learner's is the Discovery Server's address).
# Environment:
#   SRMT_FLEET_RUN_ON  how to run a command on a host: the host and the command are appended
#                      (default "ssh -o BatchMode=yes"; the namespace test uses "ip netns exec")
#   SRMT_BUILD_DIR     build folder with the executables, the same path on every host
#                      (default build/release of this checkout)
#   SRMT_FLEET_SECURITY_DIR  certificates for --secure (deploy/security/make-certs.sh's output,
#                      default deploy/security/out); secure fleets discover by multicast
#                      (no Discovery Server: see deploy/profiles/secure.xml)
# The checkout (and runs/) must be at the same path on every host (a shared file system, as on
# clusters); the profile is written into the run folder.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

usage() { sed -n '2,/^set -e/{/^#/p}' "$0"; }
[[ $# -ge 1 ]] || { usage; exit 2; }
[[ "$1" == -h || "$1" == --help ]] && { usage; exit 0; }
hosts_file=$1; shift
[[ -f "$hosts_file" ]] || { echo "launch-fleet: no hosts file $hosts_file" >&2; exit 2; }
name="fleet-$(date +%Y%m%d-%H%M%S)"
config=deploy/configs/bottleneck-directional-srmt.yaml
sets=()
domain=$((100 + $$ % 100))
port=11811
steps=0
max_seconds=600
monitor=0
secure=0
restart_learner=0
max_message_size=0
weights_multicast=""
weights_relay=0
learner_args=()
actor_args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --name) name="$2"; shift 2 ;;
    --config) config="$2"; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --max-env-steps) steps="$2"; shift 2 ;;
    --max-seconds) max_seconds="$2"; shift 2 ;;
    --monitor) monitor=1; shift ;;
    --secure) secure=1; shift ;;
    --restart-learner) restart_learner=1; shift ;;
    --max-message-size) max_message_size="$2"; shift 2 ;;
    --weights-multicast) weights_multicast="$2"; shift 2 ;;
    --weights-relay) weights_relay=1; shift ;;
    --learner-arg) learner_args+=("$2"); shift 2 ;;
    --actor-arg) actor_args+=("$2"); shift 2 ;;
    *) echo "launch-fleet: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ $weights_relay -eq 1 && -n $weights_multicast ]] &&
  { echo "launch-fleet: --weights-relay and --weights-multicast: choose one" >&2; exit 2; }
[[ $weights_relay -eq 1 && $secure -eq 1 ]] &&
  { echo "launch-fleet: --weights-relay is not available with --secure (its profile has no host participant)" >&2; exit 2; }
multicast_rule=()
if [[ -n $weights_multicast ]]; then
  group=${weights_multicast%%:*} mport=$((7401 + 250 * domain))
  [[ $weights_multicast == *:* ]] && mport=${weights_multicast#*:}
  IFS=. read -r o1 o2 o3 o4 extra <<< "$group"
  for o in "$o1" "$o2" "$o3" "$o4"; do
    [[ $o =~ ^[0-9]+$ && $o -le 255 ]] || o1=0
  done
  [[ -z $extra && $o1 -ge 224 && $o1 -le 239 ]] ||
    { echo "launch-fleet: --weights-multicast: '$group' is not an IPv4 multicast group (224.0.0.0 to 239.255.255.255)" >&2; exit 2; }
  [[ $mport =~ ^[0-9]+$ && $mport -ge 1 && $mport -le 65535 ]] ||
    { echo "launch-fleet: --weights-multicast: port must be 1..65535, not '$mport'" >&2; exit 2; }
  # Into the weights reader profile: every actor announces the group, so the writer sends
  # each sample to the group once (Fast DDS picks a multicast locator that two or more
  # readers share) and repairs to the reader that asked.
  multicast_rule=(-e "s|<data_reader profile_name=\"srmt_weights_reader\">|&<multicastLocatorList><locator><udpv4><address>$group</address><port>$mport</port></udpv4></locator></multicastLocatorList>|")
fi
read -r -a run_on <<< "${SRMT_FLEET_RUN_ON:-ssh -o BatchMode=yes}"
build_dir=$(cd "${SRMT_BUILD_DIR:-build/release}" && pwd)
[[ "$config" = /* ]] || config="$root/$config"

# ---- the hosts file
learner_host="" learner_addr=""
actor_hosts=() actor_counts=() actor_envs=()
while read -r host role count envs addr _; do
  [[ -z "${host:-}" || "$host" == \#* ]] && continue
  case "$role" in
    learner) learner_host=$host; learner_addr=${addr:-$host} ;;
    actor) actor_hosts+=("$host"); actor_counts+=("${count:-1}"); actor_envs+=("${envs:-0}") ;;
    *) echo "launch-fleet: $hosts_file: unknown role '$role' for $host" >&2; exit 2 ;;
  esac
done < "$hosts_file"
[[ -n "$learner_host" ]] || { echo "launch-fleet: $hosts_file names no learner" >&2; exit 2; }
total=0
for c in "${actor_counts[@]}"; do total=$((total + c)); done
[[ $total -gt 0 ]] || { echo "launch-fleet: $hosts_file names no actor" >&2; exit 2; }

run_dir="$root/runs/$name"
mkdir -p "$run_dir"
cp "$hosts_file" "$run_dir/hosts"
# The multi-host profile with this fleet's Discovery Server address and port.
profile="$run_dir/multihost.xml"
source_profile=deploy/profiles/multihost.xml
if [[ $secure -eq 1 ]]; then
  source_profile=deploy/profiles/secure.xml
  [[ -f $source_profile ]] || { echo "launch-fleet: --secure needs $source_profile" >&2; exit 2; }
fi
[[ $max_message_size =~ ^[0-9]+$ ]] && { [[ $max_message_size -eq 0 ]] ||
  [[ $max_message_size -ge 576 && $max_message_size -le 65500 ]]; } ||
  { echo "launch-fleet: --max-message-size must be 576..65500 bytes, not '$max_message_size'" >&2; exit 2; }
size_rule=()
if [[ $max_message_size -gt 0 ]]; then
  # Into the UDP transport descriptor (the only receiveBufferSize element of the file).
  size_rule=(-e "s|</receiveBufferSize>|&<maxMessageSize>$max_message_size</maxMessageSize>|")
fi
# The server's address and port: only inside <RemoteServer> (the relay's participant has
# loopback addresses of its own).
sed -e "/<RemoteServer/,/<\/RemoteServer>/s|<address>127.0.0.1</address>|<address>$learner_addr</address>|" \
    -e "/<RemoteServer/,/<\/RemoteServer>/s|<port>11811</port>|<port>$port</port>|" \
    "${size_rule[@]}" "${multicast_rule[@]}" "$source_profile" > "$profile"
if [[ -n $weights_multicast ]] && ! grep -q "<multicastLocatorList><locator><udpv4><address>$group<" "$profile"; then
  echo "launch-fleet: --weights-multicast: $source_profile has no srmt_weights_reader profile to put the group in" >&2
  exit 2
fi
security_dir=$(cd "${SRMT_FLEET_SECURITY_DIR:-deploy/security/out}" 2>/dev/null && pwd || true)

common=(--config "$config" "${sets[@]}" --set "sampling.num_workers=$total" --experiment "$name"
        --domain "$domain")
# profile_for ROLE: the profile a process of that role uses (--secure: its own certificates).
profile_for() {
  local role=$1
  if [[ $secure -eq 0 ]]; then echo "$profile"; return; fi
  local p="$run_dir/secure-$role.xml"
  [[ -f "$p" ]] || sed -e "s|@SECURITY_DIR@|$security_dir|g" -e "s|@ROLE@|$role|g" "$profile" > "$p"
  echo "$p"
}

# on_host HOST SCRIPT: runs the sh SCRIPT on HOST (ssh gets it as one quoted string).
on_host() {
  local host=$1 script=$2
  if [[ "$(basename "${run_on[0]}")" == ssh ]]; then
    "${run_on[@]}" "$host" "sh -c $(printf '%q' "$script")"
  else
    "${run_on[@]}" "$host" sh -c "$script"
  fi
}

pids=() names=() hosts=()
# start HOST NAME CMD...: runs CMD on HOST, its output in runs/<name>/NAME.log, its pid (on
# that host) in runs/<name>/NAME.pid.
start() {
  local host=$1 pname=$2; shift 2
  local cmd
  cmd=$(printf '%q ' "$@")
  on_host "$host" "echo \$\$ > '$run_dir/$pname.pid'; exec $cmd" \
    > "$run_dir/$pname.log" 2>&1 < /dev/null &
  pids+=($!) names+=("$pname") hosts+=("$host")
  echo "launch-fleet: $pname on $host (log runs/$name/$pname.log)"
}
# signal_remote SIG INDEX: sends SIG to process INDEX on its host.
signal_remote() {
  local sig=$1 i=$2 f="$run_dir/${names[$2]}.pid"
  [[ -f "$f" ]] || return 0
  on_host "${hosts[$i]}" "kill -$sig \$(cat '$f') 2>/dev/null" < /dev/null || true
}
alive() { kill -0 "${pids[$1]}" 2>/dev/null; }
stopping=0
stop_all() {
  [[ $stopping -eq 1 ]] && return
  stopping=1
  echo "launch-fleet: stopping ($1)"
  # The learner first (it writes its final weights and tells the actors), then the rest.
  for i in "${!names[@]}"; do [[ "${names[$i]}" == learner* ]] && signal_remote TERM "$i"; done
  for _ in $(seq 1 600); do
    local running=0
    for i in "${!names[@]}"; do
      [[ "${names[$i]}" == learner* ]] && alive "$i" && running=1
    done
    [[ $running -eq 0 ]] && break
    sleep 0.1
  done
  for i in "${!names[@]}"; do
    [[ "${names[$i]}" == discovery-server ]] && continue
    alive "$i" && signal_remote TERM "$i"
  done
  # 10 s, and 0.1 s more per actor: 128 actors stopping at once on two cores took over 10 s
  # (tests/multihost/netns_scale.sh).
  for _ in $(seq 1 $((100 + total))); do
    local running=0
    for i in "${!names[@]}"; do
      [[ "${names[$i]}" != discovery-server ]] && alive "$i" && running=1
    done
    [[ $running -eq 0 ]] && break
    sleep 0.1
  done
  for i in "${!names[@]}"; do
    if alive "$i" && [[ "${names[$i]}" != discovery-server ]]; then
      echo "launch-fleet: ${names[$i]} killed"
      signal_remote KILL "$i"
    fi
  done
  for i in "${!names[@]}"; do
    [[ "${names[$i]}" == discovery-server ]] || continue
    signal_remote TERM "$i"
    sleep 0.5
    alive "$i" && signal_remote KILL "$i"
  done
  wait 2>/dev/null || true
  rm -f "$run_dir"/*.pid
}
trap 'stop_all signal; exit 130' INT TERM

# ---- the fleet
# Secure fleets discover by multicast (deploy/profiles/secure.xml says why), the others
# through the Discovery Server.
if [[ $secure -eq 0 ]]; then
  # UDP only (deploy/profiles/discovery-server.xml says why).
  start "$learner_host" discovery-server fast-discovery-server -i 0 -l "$learner_addr" -p "$port" \
    -x "$root/deploy/profiles/discovery-server.xml"
  sleep 1
fi
learner_cmd=("$build_dir/learner/fleet/srmt_learner" "${common[@]}" --profile "$(profile_for learner)"
             --max-seconds "$max_seconds" --run-dir "$run_dir/learner" --progress-every 5)
[[ $steps -gt 0 ]] && learner_cmd+=(--max-env-steps "$steps")
start "$learner_host" learner "${learner_cmd[@]}" "${learner_args[@]}"
if [[ $monitor -eq 1 ]]; then
  start "$learner_host" monitor "$build_dir/learner/monitor/srmt_monitor" --domain "$domain" \
    --profile "$(profile_for monitor)" --experiment "$name" --jsonl "$run_dir/monitor.jsonl" \
    --plot "$run_dir/plots" --until-finished --refresh 5
fi
worker=0
for h in "${!actor_hosts[@]}"; do
  for k in $(seq 1 "${actor_counts[$h]}"); do
    args=("$build_dir/actor/process/srmt_actor" "${common[@]}" --profile "$(profile_for actor)"
          --worker-id "$worker" --learner-timeout 60 --progress-every 10
          --run-dir "$run_dir/actors")
    [[ "${actor_envs[$h]}" -gt 0 ]] && args+=(--envs "${actor_envs[$h]}")
    if [[ $weights_relay -eq 1 ]]; then
      role=follow
      [[ $k -eq 1 ]] && role=forward
      args+=(--weights-relay "$role" --relay-domain $(( (domain + 1) % 233 )))
    fi
    start "${actor_hosts[$h]}" "actor-${actor_hosts[$h]}-$k" "${args[@]}" "${actor_args[@]}"
    worker=$((worker + 1))
  done
done

# ---- until the learner ends (budget) or a signal
learner_index=$((1 - secure))
restarts=0
while true; do
  while alive "$learner_index"; do sleep 1; done
  rc=0
  wait "${pids[$learner_index]}" || rc=$?
  [[ $restart_learner -eq 1 && $stopping -eq 0 && $rc -ge 128 ]] || break
  restarts=$((restarts + 1))
  echo "launch-fleet: the learner died (status $rc); restarting it with --resume ($restarts)"
  start "$learner_host" "learner-r$restarts" "${learner_cmd[@]}" "${learner_args[@]}" \
    --resume "$run_dir/learner"
  learner_index=$((${#pids[@]} - 1))
done
stop_all "learner exited with $rc"
echo "launch-fleet: logs in runs/$name/"
grep -h "learner done" "$run_dir"/learner*.log || true
exit "$rc"
