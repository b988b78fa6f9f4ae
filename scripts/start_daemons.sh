# Sourced by the experiment scripts: starts glean-server (every shipped model, or those of the
# repository REPO names) and glean-sim on free loopback ports, logging to $run/server.log and
# $run/sim.log, and stops both (SIGTERM, drained) however the sourcing script ends. Needs $run (a
# directory) and, optionally, the array sim_flags (more glean-sim serve flags). Sets $server and
# $sim (host:port).
mkdir -p "$run"
rm -f "$run"/server.ports "$run"/sim.ports
"${BIN:-./build/bin}"/glean-server --model_repository "${REPO:-model_repository}" \
  --host 127.0.0.1 --port 0 --metrics_address 127.0.0.1:0 --port_file "$run/server.ports" \
  2> "$run/server.log" &
server_pid=$!
"${BIN:-./build/bin}"/glean-sim serve --host 127.0.0.1 --port 0 --metrics_address 127.0.0.1:0 \
  --port_file "$run/sim.ports" ${sim_flags[@]+"${sim_flags[@]}"} 2> "$run/sim.log" &
sim_pid=$!
trap 'kill -TERM $server_pid $sim_pid 2>/dev/null; wait $server_pid $sim_pid 2>/dev/null || true' EXIT
for _ in $(seq 300); do
  [ -f "$run/server.ports" ] && [ -f "$run/sim.ports" ] && break
  sleep 0.1
done
[ -f "$run/server.ports" ] || { cat "$run/server.log"; exit 1; }
[ -f "$run/sim.ports" ] || { cat "$run/sim.log"; exit 1; }
port() { sed -n "s/^$1=//p" "$2"; }
server=127.0.0.1:$(port grpc_port "$run/server.ports")
sim=127.0.0.1:$(port grpc_port "$run/sim.ports")
echo "glean-server on $server (metrics :$(port metrics_port "$run/server.ports")), glean-sim on $sim"
