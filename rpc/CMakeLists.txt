# What both daemons share (glean::rpc): the gRPC server with health, reflection and TLS, token
# authentication, the status conversion, the stream outbox, the metrics endpoint, the serving
# notice and port file, the stop signals and the drain; the daemon's ports and main wired from
# them, and the flags both daemons take. Never depends on models/ or sim/.
glean_library(rpc
  SOURCES auth.cc daemon_flags.cc daemon_ports.cc daemon_security.cc drain.cc grpc_server.cc
          metrics.cc run_daemon.cc server_tls.cc serving_notice.cc status.cc stop_signals.cc
  PUBLIC glean::base gRPC::grpc++ prometheus-cpp::core prometheus-cpp::pull CLI11::CLI11
         absl::status absl::statusor absl::synchronization absl::time
  PRIVATE gRPC::grpc++_reflection OpenSSL::Crypto absl::strings)

glean_test(rpc_test
  SOURCES auth_test.cc drain_test.cc grpc_server_test.cc metrics_test.cc serving_notice_test.cc
          status_test.cc stop_signals_test.cc stream_outbox_test.cc daemon_ports_test.cc
  LIBS glean::rpc glean::grpc_services glean::base absl::strings absl::synchronization
  TIMEOUT 120)
