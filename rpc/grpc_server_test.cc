#include "rpc/grpc_server.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/descriptor.pb.h"
#include "google/protobuf/message.h"
#include "grpcpp/generic/generic_stub.h"
#include "grpcpp/support/byte_buffer.h"
#include "gtest/gtest.h"
#include "rpc/rpc_testing.h"

namespace glean::rpc {
namespace {

using ::google::protobuf::Descriptor;
using ::google::protobuf::DescriptorPool;
using ::google::protobuf::Message;
using ::google::protobuf::MessageFactory;
using HealthResponse = ::grpc::health::v1::HealthCheckResponse;
using testing::FixedStatusSimulator;
using testing::HealthOf;
using testing::LoopbackChannel;

constexpr char kReflectionMethod[] =
    "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo";

// A reflection message built from the descriptors gRPC's reflection library registers.
std::unique_ptr<Message> NewReflectionMessage(const std::string& type) {
  const Descriptor* descriptor =
      DescriptorPool::generated_pool()->FindMessageTypeByName("grpc.reflection.v1alpha." + type);
  if (descriptor == nullptr) return nullptr;
  return std::unique_ptr<Message>(
      MessageFactory::generated_factory()->GetPrototype(descriptor)->New());
}

bool Await(grpc::CompletionQueue& queue) {
  void* tag = nullptr;
  bool ok = false;
  const auto deadline = std::chrono::system_clock::now() + std::chrono::seconds(10);
  return queue.AsyncNext(&tag, &ok, deadline) == grpc::CompletionQueue::GOT_EVENT && ok;
}

// One ServerReflectionInfo exchange: sends a request whose oneof field `field` is `value` and
// returns the one response, or null when the call failed.
std::unique_ptr<Message> AskReflection(int port, const std::string& field,
                                       const std::string& value) {
  std::unique_ptr<Message> request = NewReflectionMessage("ServerReflectionRequest");
  std::unique_ptr<Message> response = NewReflectionMessage("ServerReflectionResponse");
  if (request == nullptr || response == nullptr) return nullptr;
  request->GetReflection()->SetString(request.get(),
                                      request->GetDescriptor()->FindFieldByName(field), value);
  std::string bytes = request->SerializeAsString();
  grpc::Slice slice(bytes);
  grpc::ByteBuffer out(&slice, 1);

  grpc::GenericStub stub(LoopbackChannel(port));
  grpc::CompletionQueue queue;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  std::unique_ptr<grpc::GenericClientAsyncReaderWriter> call =
      stub.PrepareCall(&context, kReflectionMethod, &queue);
  grpc::ByteBuffer in;
  grpc::Status status;
  bool ok = false;
  call->StartCall(nullptr);
  if (Await(queue)) {
    call->Write(out, nullptr);
    if (Await(queue)) {
      call->WritesDone(nullptr);
      if (Await(queue)) {
        call->Read(&in, nullptr);
        ok = Await(queue);
      }
    }
  }
  call->Finish(&status, nullptr);
  Await(queue);
  queue.Shutdown();
  void* tag;
  bool event_ok;
  while (queue.Next(&tag, &event_ok)) {
  }
  std::vector<grpc::Slice> slices;
  if (!ok || !status.ok() || !in.Dump(&slices).ok()) return nullptr;
  std::string received;
  for (const grpc::Slice& s : slices) received.append(s.begin(), s.end());
  if (!response->ParseFromString(received)) return nullptr;
  return response;
}

std::vector<std::string> ListedServices(int port) {
  std::unique_ptr<Message> response = AskReflection(port, "list_services", "");
  if (response == nullptr) return {};
  const auto* reflection = response->GetReflection();
  const Message& list = reflection->GetMessage(
      *response, response->GetDescriptor()->FindFieldByName("list_services_response"));
  const auto* service_field = list.GetDescriptor()->FindFieldByName("service");
  std::vector<std::string> names;
  for (int i = 0; i < list.GetReflection()->FieldSize(list, service_field); ++i) {
    const Message& service = list.GetReflection()->GetRepeatedMessage(list, service_field, i);
    names.push_back(service.GetReflection()->GetString(
        service, service.GetDescriptor()->FindFieldByName("name")));
  }
  return names;
}

// The names of the files the reflection service sends for `symbol`.
std::vector<std::string> FilesContaining(int port, const std::string& symbol) {
  std::unique_ptr<Message> response = AskReflection(port, "file_containing_symbol", symbol);
  if (response == nullptr) return {};
  const Message& files = response->GetReflection()->GetMessage(
      *response, response->GetDescriptor()->FindFieldByName("file_descriptor_response"));
  const auto* field = files.GetDescriptor()->FindFieldByName("file_descriptor_proto");
  std::vector<std::string> names;
  for (int i = 0; i < files.GetReflection()->FieldSize(files, field); ++i) {
    google::protobuf::FileDescriptorProto file;
    if (file.ParseFromString(files.GetReflection()->GetRepeatedString(files, field, i))) {
      names.push_back(file.name());
    }
  }
  return names;
}

TEST(GrpcServerTest, PortZeroPicksAPortThatServesTheServices) {
  FixedStatusSimulator service(absl::OkStatus());
  absl::StatusOr<std::unique_ptr<GrpcServer>> server =
      GrpcServer::Start(GrpcServerOptions(), {&service});
  ASSERT_TRUE(server.ok()) << server.status();
  ASSERT_GT((*server)->port(), 0);
  auto stub = glean::v1::Simulator::NewStub(LoopbackChannel((*server)->port()));
  grpc::ClientContext context;
  glean::v1::SimulatorDescription description;
  EXPECT_TRUE(stub->Describe(&context, glean::v1::DescribeRequest(), &description).ok());
}

TEST(GrpcServerTest, HealthIsServingUntilShutdownBegins) {
  FixedStatusSimulator service(absl::OkStatus());
  absl::StatusOr<std::unique_ptr<GrpcServer>> server =
      GrpcServer::Start(GrpcServerOptions(), {&service});
  ASSERT_TRUE(server.ok()) << server.status();
  const int port = (*server)->port();
  EXPECT_EQ(HealthOf(port, ""), HealthResponse::SERVING);
  (*server)->SetNotServing();
  EXPECT_EQ(HealthOf(port, ""), HealthResponse::NOT_SERVING);
  (*server)->Shutdown(absl::Seconds(1));
  EXPECT_EQ(HealthOf(port, ""), -static_cast<int>(grpc::StatusCode::UNAVAILABLE));
  (*server)->Shutdown(absl::Seconds(1));  // idempotent
}

TEST(GrpcServerTest, HealthNamesEachServiceAndDrainTurnsThemAllNotServing) {
  FixedStatusSimulator service(absl::OkStatus());
  GrpcServerOptions options;
  options.health_services = {"glean.v1.Simulator"};
  absl::StatusOr<std::unique_ptr<GrpcServer>> server = GrpcServer::Start(options, {&service});
  ASSERT_TRUE(server.ok()) << server.status();
  const int port = (*server)->port();
  EXPECT_EQ(HealthOf(port, "glean.v1.Simulator"), HealthResponse::SERVING);
  EXPECT_EQ(HealthOf(port, "glean.v1.Planner"), -static_cast<int>(grpc::StatusCode::NOT_FOUND));
  (*server)->SetNotServing();
  EXPECT_EQ(HealthOf(port, ""), HealthResponse::NOT_SERVING);
  EXPECT_EQ(HealthOf(port, "glean.v1.Simulator"), HealthResponse::NOT_SERVING);
}

TEST(GrpcServerTest, ASecondServerOnATakenPortFailsSayingTheAddressIsInUse) {
  FixedStatusSimulator service(absl::OkStatus());
  absl::StatusOr<std::unique_ptr<GrpcServer>> first =
      GrpcServer::Start(GrpcServerOptions(), {&service});
  ASSERT_TRUE(first.ok()) << first.status();
  FixedStatusSimulator other(absl::OkStatus());
  GrpcServerOptions options;
  options.port = (*first)->port();
  absl::StatusOr<std::unique_ptr<GrpcServer>> second = GrpcServer::Start(options, {&other});
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(
      second.status().message(),
      absl::StrCat("port: cannot listen on 127.0.0.1:", options.port, ": the address is in use"));
}

TEST(GrpcServerTest, TlsFilesItCannotUseAreNamedWithTheirFlag) {
  FixedStatusSimulator service(absl::OkStatus());
  GrpcServerOptions options;
  options.tls.cert_file = ::testing::TempDir() + "/no_such_cert.pem";
  options.tls.key_file = ::testing::TempDir() + "/no_such_key.pem";
  absl::StatusOr<std::unique_ptr<GrpcServer>> server = GrpcServer::Start(options, {&service});
  ASSERT_FALSE(server.ok());
  EXPECT_EQ(server.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(server.status().message().find("--tls_cert: cannot read " + options.tls.cert_file),
            absl::string_view::npos)
      << server.status();
  options.tls.cert_file.clear();
  server = GrpcServer::Start(options, {&service});
  ASSERT_FALSE(server.ok());
  EXPECT_NE(server.status().message().find("--tls_cert: empty, but --tls_key"),
            absl::string_view::npos)
      << server.status();
}

TEST(GrpcServerTest, ReflectionListsAndDescribesTheServices) {
  FixedStatusSimulator service(absl::OkStatus());
  absl::StatusOr<std::unique_ptr<GrpcServer>> server =
      GrpcServer::Start(GrpcServerOptions(), {&service});
  ASSERT_TRUE(server.ok()) << server.status();
  const std::vector<std::string> services = ListedServices((*server)->port());
  for (const char* name : {"glean.v1.Simulator", "grpc.health.v1.Health",
                           "grpc.reflection.v1alpha.ServerReflection"}) {
    EXPECT_NE(std::find(services.begin(), services.end(), name), services.end()) << name;
  }
  const std::vector<std::string> files = FilesContaining((*server)->port(), "glean.v1.Simulator");
  EXPECT_NE(std::find(files.begin(), files.end(), "glean/v1/simulator.proto"), files.end());
}

TEST(GrpcServerTest, AnAddressItCannotListenOnIsUnavailableAndNamed) {
  FixedStatusSimulator service(absl::OkStatus());
  GrpcServerOptions options;
  options.host = "192.0.2.1";  // TEST-NET-1: no local interface
  absl::StatusOr<std::unique_ptr<GrpcServer>> server = GrpcServer::Start(options, {&service});
  ASSERT_FALSE(server.ok());
  EXPECT_EQ(server.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(server.status().message().find("port: cannot listen on 192.0.2.1:0"),
            absl::string_view::npos)
      << server.status();
}

TEST(GrpcServerTest, AServiceErrorReachesTheCallerWithItsCodeAndMessage) {
  FixedStatusSimulator service(absl::ResourceExhaustedError("queue_capacity: 4 requests wait"));
  absl::StatusOr<std::unique_ptr<GrpcServer>> server =
      GrpcServer::Start(GrpcServerOptions(), {&service});
  ASSERT_TRUE(server.ok()) << server.status();
  auto stub = glean::v1::Simulator::NewStub(LoopbackChannel((*server)->port()));
  grpc::ClientContext context;
  glean::v1::SimulatorDescription description;
  const grpc::Status status = stub->Describe(&context, glean::v1::DescribeRequest(), &description);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(status.error_message(), "queue_capacity: 4 requests wait");
}

}  // namespace
}  // namespace glean::rpc
